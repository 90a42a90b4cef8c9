using System;
using System.Collections.Generic;
using System.IO;
using Byoc.Interop;
using UnityEditor;
using UnityEditor.UIElements;
using UnityEngine;
using UnityEngine.UIElements;
using UnityEngine.Video;
using Object = UnityEngine.Object;

namespace Byoc.EditorTools
{
    /// <summary>The animation toolkit: the paper's four areas. Input (a picture or a video, shown at
    /// the current frame), the character preview, the interaction panel (initialize, frame
    /// navigation, playback, adjust a blendshape, preferences, keyframes, export, undo) and the
    /// frame diagram (mean coefficient per frame: white frame, green keyframe, red adjusted; the
    /// red line is the playhead; click or drag to seek). Adjustments go to a per-user feedback
    /// log that the training wizard fine-tunes the adapter from.</summary>
    public sealed class ByocToolkitWindow : EditorWindow
    {
        [SerializeField] ByocAdapterAsset adapterAsset;
        [SerializeField] GameObject character;
        [SerializeField] Texture2D inputImage;
        [SerializeField] VideoClip inputVideo;
        [SerializeField] int maxVideoFrames = 0;
        // frames of the video where the performer holds a relaxed face and turns their head
        // (0 frames: none): what a turn alone shows of their face is taken out of every frame
        [SerializeField] int headTurnsFirst = 0;
        [SerializeField] int headTurnsFrames = 0;
        [SerializeField] string targetName = "jawOpen";

        // native session (freed in OnDisable / on re-initialize)
        Adapter _adapter;
        Tracker _tracker;
        // frames to the clip: the same route as `byoc animate` (raw adapter values, the clip's neutral)
        Recording _recording;
        Clip _clip;
        FeedbackLog _log;
        CharacterStage _stage;
        VideoReader _video;

        string[] _names = new string[0];
        ByocDiagramRow[] _diagram = new ByocDiagramRow[0];
        float[] _values = new float[0];
        readonly float[] _rotation = new float[4];
        readonly List<Texture2D> _thumbs = new List<Texture2D>();
        int _frame;
        int _target;

        enum Playback { None, Backward, Forward, Anim }
        Playback _playback;
        double _playClock;
        double _playTime;

        // UI
        Label _status;
        Label _frameLabel;
        IMGUIContainer _inputView, _previewView, _diagramView;
        TextField _nameField;
        IntegerField _indexField;
        Slider _valueSlider;
        bool _syncing;

        [MenuItem("Window/BYOC/Animation Toolkit")]
        public static void Open()
        {
            GetWindow<ByocToolkitWindow>("BYOC Toolkit").Show();
        }

        void OnEnable()
        {
            EditorApplication.update += Tick;
        }

        void OnDisable()
        {
            EditorApplication.update -= Tick;
            EditorUtility.ClearProgressBar();
            EndSession();
        }

        // ---- layout ----------------------------------------------------------------------

        void CreateGUI()
        {
            VisualElement root = rootVisualElement;
            root.style.flexDirection = FlexDirection.Column;

            var setup = Row();
            var adapterField = new ObjectField("Adapter") { objectType = typeof(ByocAdapterAsset), value = adapterAsset };
            adapterField.RegisterValueChangedCallback(e => adapterAsset = (ByocAdapterAsset)e.newValue);
            var characterField = new ObjectField("Character") { objectType = typeof(GameObject), allowSceneObjects = true, value = character };
            characterField.RegisterValueChangedCallback(e => { character = (GameObject)e.newValue; RebuildStage(); });
            var imageField = new ObjectField("Picture") { objectType = typeof(Texture2D), value = inputImage };
            imageField.RegisterValueChangedCallback(e => inputImage = (Texture2D)e.newValue);
            var videoField = new ObjectField("Video") { objectType = typeof(VideoClip), value = inputVideo };
            videoField.RegisterValueChangedCallback(e => inputVideo = (VideoClip)e.newValue);
            foreach (var f in new VisualElement[] { adapterField, characterField, imageField, videoField })
            {
                f.style.flexGrow = 1;
                setup.Add(f);
            }
            root.Add(setup);

            // a video's head-turn calibration: the frames where the performer holds a relaxed face
            // and turns their head (left, right, up, down, a tilt; at least 8 with a face), taken
            // out of every frame's reading as the adapters' training renders have theirs taken out
            var turns = Row();
            var turnsFirst = new IntegerField("Head turns from frame") { value = headTurnsFirst };
            turnsFirst.RegisterValueChangedCallback(e => headTurnsFirst = Math.Max(0, e.newValue));
            var turnsFrames = new IntegerField("frames (0: none)") { value = headTurnsFrames };
            turnsFrames.RegisterValueChangedCallback(e => headTurnsFrames = Math.Max(0, e.newValue));
            turns.Add(turnsFirst);
            turns.Add(turnsFrames);
            root.Add(turns);

            // the input and the character side by side
            var views = Row();
            views.style.flexGrow = 1;
            views.style.minHeight = 200;
            _inputView = new IMGUIContainer(DrawInput);
            _previewView = new IMGUIContainer(DrawPreview);
            views.Add(Panel("Input", _inputView));
            views.Add(Panel("Character", _previewView));
            root.Add(views);

            // the interaction panel
            var controls = Row();
            controls.style.flexWrap = Wrap.Wrap;
            controls.Add(new Button(Initialize) { text = "Initialize" });
            controls.Add(new Button(() => Seek(_frame - 1)) { text = "◀ Prev" });
            controls.Add(new Button(() => StartPlayback(Playback.Backward)) { text = "◀◀ Play back" });
            controls.Add(new Button(() => _playback = Playback.None) { text = "■ Stop" });
            controls.Add(new Button(() => StartPlayback(Playback.Forward)) { text = "Play forward ▶▶" });
            controls.Add(new Button(() => Seek(_frame + 1)) { text = "Next ▶" });
            controls.Add(new Button(() => StartPlayback(Playback.Anim)) { text = "Play Anim" });
            _frameLabel = new Label("no clip");
            _frameLabel.style.unityTextAlign = TextAnchor.MiddleLeft;
            _frameLabel.style.minWidth = 120;
            controls.Add(_frameLabel);
            root.Add(controls);

            var adjust = Row();
            adjust.style.flexWrap = Wrap.Wrap;
            _nameField = new TextField("Blendshape") { value = targetName };
            _nameField.style.minWidth = 220;
            _nameField.RegisterValueChangedCallback(e => OnTargetName(e.newValue));
            _indexField = new IntegerField("Index") { value = 0 };
            _indexField.style.minWidth = 120;
            _indexField.RegisterValueChangedCallback(e => OnTargetIndex(e.newValue));
            _valueSlider = new Slider("Value", 0f, 1f) { value = 0f };
            _valueSlider.style.minWidth = 240;
            _valueSlider.style.flexGrow = 1;
            // dragging previews the value on the character; Adjust Blendshape commits it
            _valueSlider.RegisterValueChangedCallback(e => PreviewValue(e.newValue));
            adjust.Add(_nameField);
            adjust.Add(_indexField);
            adjust.Add(_valueSlider);
            adjust.Add(new Button(AdjustBlendshape) { text = "Adjust Blendshape" });
            adjust.Add(new Button(ApplyPreference) { text = "Apply Preference" });
            adjust.Add(new Button(ClearPreference) { text = "Clear Preference" });
            adjust.Add(new Button(AddKeyframe) { text = "Add Keyframe" });
            adjust.Add(new Button(ShowExportMenu) { text = "Export Results ▾" });
            adjust.Add(new Button(UndoAdjustment) { text = "Undo" });
            root.Add(adjust);

            _diagramView = new IMGUIContainer(DrawDiagram);
            _diagramView.style.height = 90;
            _diagramView.style.marginTop = 4;
            root.Add(Panel("Frames", _diagramView));

            _status = new Label("Pick an adapter, a character and a picture or a video, then Initialize.");
            _status.style.whiteSpace = WhiteSpace.Normal;
            root.Add(_status);
        }

        static VisualElement Row()
        {
            var r = new VisualElement();
            r.style.flexDirection = FlexDirection.Row;
            return r;
        }

        static VisualElement Panel(string title, VisualElement content)
        {
            var p = new VisualElement();
            p.style.flexGrow = 1;
            p.style.flexBasis = 0;
            p.style.marginLeft = 2;
            p.style.marginRight = 2;
            var l = new Label(title);
            l.style.unityFontStyleAndWeight = FontStyle.Bold;
            p.Add(l);
            content.style.flexGrow = 1;
            p.Add(content);
            return p;
        }

        // ---- session ---------------------------------------------------------------------

        void EndSession()
        {
            _playback = Playback.None;
            if (_video != null) { _video.Dispose(); _video = null; }
            if (_log != null) { _log.Dispose(); _log = null; }
            if (_clip != null) { _clip.Dispose(); _clip = null; }
            if (_recording != null) { _recording.Dispose(); _recording = null; }
            if (_tracker != null) { _tracker.Dispose(); _tracker = null; }
            if (_adapter != null) { _adapter.Dispose(); _adapter = null; }
            if (_stage != null) { _stage.Dispose(); _stage = null; }
            foreach (var t in _thumbs) if (t != null) DestroyImmediate(t);
            _thumbs.Clear();
            _diagram = new ByocDiagramRow[0];
        }

        void Initialize()
        {
            try
            {
                EndSession();
                if (adapterAsset == null) throw new InvalidOperationException("Pick an adapter (.byoc) first.");
                if (inputImage == null && inputVideo == null) throw new InvalidOperationException("Pick a picture or a video.");
                _adapter = adapterAsset.Load();
                _names = _adapter.Names;
                _values = new float[_names.Length];
                var options = Tracker.DefaultOptions();
                options.Still = inputVideo == null ? 1u : 0u;
                _tracker = Tracker.Open(ByocEditorUtil.ModelsFolder(), ByocPlugins.OnnxRuntimePath(), options);
                if (inputVideo == null)
                {
                    // one picture is its own median: it is read against the generic face
                    _recording = Recording.Create(_adapter, ClipNeutral.Generic);
                    var pixels = UnityFrames.ReadTexture(inputImage, 1280, null);
                    bool found = _recording.Push(_tracker, pixels.GetRawTextureData<byte>(), pixels.width, pixels.height, 0.0);
                    _thumbs.Add(Thumbnail(pixels));
                    DestroyImmediate(pixels);
                    if (!found) throw new InvalidOperationException("No face found in " + inputImage.name + ".");
                    _clip = _recording.FinishPicture();
                    _recording.Dispose();
                    _recording = null;
                    OnClipReady();
                }
                else
                {
                    // the clip's own median face as the neutral, as `byoc animate` does by default
                    _recording = Recording.Create(_adapter, ClipNeutral.Auto);
                    _recording.SetHeadTurns(headTurnsFirst, headTurnsFrames);
                    _video = new VideoReader(inputVideo, 640);
                    SetStatus("Reading " + inputVideo.name + " frame by frame...");
                }
            }
            catch (Exception e)
            {
                Fail(e);
            }
        }

        void OnClipReady()
        {
            EditorUtility.ClearProgressBar();
            if (_clip.FrameCount == 0) throw new InvalidOperationException("The input gave no frames.");
            _log = FeedbackLog.Open(ByocEditorUtil.FeedbackLogPath(adapterAsset), _clip);
            RebuildStage();
            OnTargetName(_nameField != null ? _nameField.value : targetName);
            Seek(0);
            double t, duration, fps;
            _clip.Timing(0, out t, out duration, out fps);
            SetStatus(_clip.FrameCount + " frames, " + duration.ToString("0.00") + " s at " + fps.ToString("0.#") + " fps. Adjustments are logged to " + _log.Path);
        }

        void RebuildStage()
        {
            if (_stage != null) { _stage.Dispose(); _stage = null; }
            if (character == null || _names.Length == 0) return;
            try
            {
                _stage = new CharacterStage(character, 512, 512, 1.6f, _names, Byoc.Interop.Binding.DefaultThreshold);
                if (_clip != null) ShowFrame(_frame);
            }
            catch (Exception e)
            {
                Fail(e);
            }
        }

        Texture2D Thumbnail(Texture2D full)
        {
            var t = UnityFrames.ReadTexture(full, 320, null);
            t.hideFlags = HideFlags.HideAndDontSave;
            return t;
        }

        // ---- per-frame update ------------------------------------------------------------

        void Tick()
        {
            if (_video != null) StepVideo();
            if (_playback != Playback.None && _clip != null) StepPlayback();
        }

        void StepVideo()
        {
            try
            {
                Texture frame;
                long index;
                VideoReader.State s = _video.Poll(out frame, out index);
                if (s == VideoReader.State.Frame)
                {
                    var pixels = UnityFrames.ReadTexture(frame, _video.MaxWidth, null);
                    double time = index / _video.FrameRate;
                    _recording.Push(_tracker, pixels.GetRawTextureData<byte>(), pixels.width, pixels.height, time);
                    _thumbs.Add(Thumbnail(pixels));
                    DestroyImmediate(pixels);
                    bool enough = maxVideoFrames > 0 && _recording.FrameCount >= maxVideoFrames;
                    if (enough) s = VideoReader.State.Done;
                    else _video.Next();
                }
                int read = _recording.FrameCount;
                float progress = _video.FrameCount > 0 ? read / (float)_video.FrameCount : 0f;
                if (s != VideoReader.State.Done && EditorUtility.DisplayCancelableProgressBar("BYOC", "Processing " + inputVideo.name + ": frame " + read + " of " + _video.FrameCount, progress))
                    s = VideoReader.State.Done;
                if (s == VideoReader.State.Done)
                {
                    _video.Dispose();
                    _video = null;
                    if (_recording.FrameCount == 0) throw new InvalidOperationException("The input gave no frames.");
                    _clip = _recording.Finish();
                    _recording.Dispose();
                    _recording = null;
                    OnClipReady();
                }
            }
            catch (Exception e)
            {
                if (_video != null) { _video.Dispose(); _video = null; }
                Fail(e);
            }
        }

        void StartPlayback(Playback p)
        {
            if (_clip == null) return;
            _playback = p;
            _playClock = EditorApplication.timeSinceStartup;
            _playTime = _clip.FrameTime(_frame);
        }

        void StepPlayback()
        {
            double now = EditorApplication.timeSinceStartup;
            double dt = now - _playClock;
            int n = _clip.FrameCount;
            double fps = Math.Max(1.0, _clip.Fps);
            if (_playback == Playback.Anim)
            {
                // the interpolated animation in real time
                _playClock = now;
                _playTime += dt;
                double duration = _clip.Duration;
                if (_playTime > duration) { _playTime = duration; _playback = Playback.None; }
                _clip.Evaluate(_playTime, _values, _rotation);
                ApplyToStage();
                _frame = NearestFrame(_playTime);
                RefreshLabels();
                return;
            }
            if (dt < 1.0 / fps) return;
            _playClock = now;
            int next = _frame + (_playback == Playback.Forward ? 1 : -1);
            if (next < 0 || next >= n) { _playback = Playback.None; return; }
            Seek(next);
        }

        int NearestFrame(double time)
        {
            int n = _clip.FrameCount, best = 0;
            double bestD = double.MaxValue;
            for (int i = 0; i < n; i++)
            {
                double d = Math.Abs(_clip.FrameTime(i) - time);
                if (d < bestD) { bestD = d; best = i; }
            }
            return best;
        }

        void Seek(int frame)
        {
            if (_clip == null) return;
            _frame = Mathf.Clamp(frame, 0, _clip.FrameCount - 1);
            ShowFrame(_frame);
        }

        void ShowFrame(int frame)
        {
            _clip.FrameValues(frame, _values, _rotation);
            ApplyToStage();
            _diagram = _clip.Diagram();
            RefreshLabels();
        }

        void ApplyToStage()
        {
            if (_stage != null)
            {
                _stage.SetCoefficients(_values);
                _stage.Driver.ApplyHeadRotation(HeadPose.ToUnity(_rotation));
            }
            Repaint();
            if (_previewView != null) _previewView.MarkDirtyRepaint();
            if (_inputView != null) _inputView.MarkDirtyRepaint();
            if (_diagramView != null) _diagramView.MarkDirtyRepaint();
        }

        void RefreshLabels()
        {
            if (_clip == null || _frameLabel == null) return;
            _frameLabel.text = "frame " + (_frame + 1) + " / " + _clip.FrameCount + "   t = " + _clip.FrameTime(_frame).ToString("0.000") + " s";
            if (_target >= 0 && _target < _values.Length)
            {
                _syncing = true;
                _valueSlider.SetValueWithoutNotify(_values[_target]);
                _syncing = false;
            }
        }

        // ---- target blendshape -----------------------------------------------------------

        void OnTargetName(string name)
        {
            targetName = name;
            if (_syncing || _clip == null || string.IsNullOrEmpty(name)) return;
            try
            {
                _target = _clip.BlendshapeIndex(name);
                _syncing = true;
                _indexField.SetValueWithoutNotify(_target);
                _syncing = false;
                RefreshLabels();
            }
            catch (ByocException)
            {
                // not a name (yet): keep the last target while the user types
            }
        }

        void OnTargetIndex(int index)
        {
            if (_syncing || _names.Length == 0) return;
            _target = Mathf.Clamp(index, 0, _names.Length - 1);
            _syncing = true;
            _nameField.SetValueWithoutNotify(_names[_target]);
            _indexField.SetValueWithoutNotify(_target);
            _syncing = false;
            targetName = _names[_target];
            RefreshLabels();
        }

        void PreviewValue(float v)
        {
            if (_syncing || _clip == null || _target < 0 || _target >= _values.Length) return;
            _values[_target] = v;
            ApplyToStage();
        }

        // ---- actions ---------------------------------------------------------------------

        bool NeedClip()
        {
            if (_clip != null && _video == null) return true;
            SetStatus("Initialize first.");
            return false;
        }

        void AdjustBlendshape()
        {
            if (!NeedClip()) return;
            try
            {
                bool logged = _clip.Adjust(_frame, _target, _valueSlider.value, _log);
                ShowFrame(_frame);
                SetStatus("Frame " + (_frame + 1) + ": " + _names[_target] + " = " + _valueSlider.value.ToString("0.000") + (logged ? " (logged for fine-tuning)" : ""));
            }
            catch (Exception e) { Fail(e); }
        }

        void UndoAdjustment()
        {
            if (!NeedClip()) return;
            try
            {
                bool undone = _clip.Undo(_log);
                ShowFrame(_frame);
                SetStatus(undone ? "Undid the last adjustment." : "Nothing to undo.");
            }
            catch (Exception e) { Fail(e); }
        }

        void ApplyPreference()
        {
            if (!NeedClip()) return;
            try
            {
                _clip.ApplyPreference();
                ShowFrame(_frame);
                SetStatus("Preference applied to every frame.");
            }
            catch (Exception e) { Fail(e); }
        }

        void ClearPreference()
        {
            if (!NeedClip()) return;
            try
            {
                _clip.ClearPreference();
                ShowFrame(_frame);
                SetStatus("Preference cleared.");
            }
            catch (Exception e) { Fail(e); }
        }

        void AddKeyframe()
        {
            if (!NeedClip()) return;
            try
            {
                _clip.AddKey(_frame);
                ShowFrame(_frame);
                SetStatus("Frame " + (_frame + 1) + " is a keyframe.");
            }
            catch (Exception e) { Fail(e); }
        }

        void ShowExportMenu()
        {
            if (!NeedClip()) return;
            var menu = new GenericMenu();
            menu.AddItem(new GUIContent("JSON results..."), false, ExportJson);
            menu.AddItem(new GUIContent("AnimationClip..."), false, ExportAnimationClip);
            menu.AddItem(new GUIContent("Live Link Face CSV..."), false, ExportLiveLink);
            string glb = CharacterGlb();
            if (glb != null) menu.AddItem(new GUIContent("Animated glTF (.glb)..."), false, ExportGlb);
            else menu.AddDisabledItem(new GUIContent("Animated glTF (.glb) (the character is not a .glb asset)"));
            menu.ShowAsContext();
        }

        string BaseName()
        {
            string input = inputVideo != null ? inputVideo.name : inputImage != null ? inputImage.name : "clip";
            return (character != null ? character.name + "_" : "") + input;
        }

        void ExportJson()
        {
            string path = EditorUtility.SaveFilePanel("Export BYOC results", ByocEditorUtil.ProjectRoot, BaseName() + ".json", "json");
            if (string.IsNullOrEmpty(path)) return;
            try { _clip.ExportJson(path); SetStatus("Wrote " + path); RefreshIfInProject(path); }
            catch (Exception e) { Fail(e); }
        }

        void ExportLiveLink()
        {
            string path = EditorUtility.SaveFilePanel("Export Live Link Face CSV", ByocEditorUtil.ProjectRoot, BaseName() + ".csv", "csv");
            if (string.IsNullOrEmpty(path)) return;
            try { _clip.ExportLiveLink(path); SetStatus("Wrote " + path); RefreshIfInProject(path); }
            catch (Exception e) { Fail(e); }
        }

        string CharacterGlb()
        {
            if (character == null) return null;
            Object source = PrefabUtility.GetCorrespondingObjectFromOriginalSource(character);
            string p = AssetDatabase.GetAssetPath(source != null ? source : character);
            return !string.IsNullOrEmpty(p) && p.EndsWith(".glb", StringComparison.OrdinalIgnoreCase) ? ByocEditorUtil.FullPath(p) : null;
        }

        void ExportGlb()
        {
            string glb = CharacterGlb();
            string path = EditorUtility.SaveFilePanel("Export animated glTF", ByocEditorUtil.ProjectRoot, BaseName() + "_animated.glb", "glb");
            if (string.IsNullOrEmpty(path) || glb == null) return;
            try { _clip.ExportGlb(glb, path); SetStatus("Wrote " + path); RefreshIfInProject(path); }
            catch (Exception e) { Fail(e); }
        }

        void ExportAnimationClip()
        {
            if (_stage == null) { SetStatus("Pick a character to export an AnimationClip for."); return; }
            string path = EditorUtility.SaveFilePanelInProject("Export AnimationClip", BaseName() + ".anim", "anim", "Blendshape and head curves for " + character.name);
            if (string.IsNullOrEmpty(path)) return;
            try
            {
                EditorUtility.DisplayProgressBar("BYOC", "Building the AnimationClip (" + _clip.FrameCount + " frames)", 0.3f);
                var frames = ClipFrames.From(_clip);
                var clip = AnimationClipExporter.Save(frames, _stage.Driver, path);
                EditorGUIUtility.PingObject(clip);
                SetStatus("Wrote " + path + " (" + frames.Count + " keys per curve, linear tangents).");
            }
            catch (Exception e) { Fail(e); }
            finally
            {
                EditorUtility.ClearProgressBar();
                ShowFrame(_frame);
            }
        }

        static void RefreshIfInProject(string path)
        {
            string asset = ByocEditorUtil.ToAssetPath(path);
            if (asset != null && asset.StartsWith("Assets/", StringComparison.Ordinal)) AssetDatabase.ImportAsset(asset);
        }

        // ---- drawing ---------------------------------------------------------------------

        void DrawInput()
        {
            Rect r = _inputView.contentRect;
            if (r.width < 4 || r.height < 4) return;
            EditorGUI.DrawRect(r, new Color(0.12f, 0.12f, 0.12f));
            Texture t = null;
            if (_thumbs.Count > 0)
            {
                // a picture clip shows its one picture on every frame
                t = _thumbs[Mathf.Clamp(_thumbs.Count == 1 ? 0 : _frame, 0, _thumbs.Count - 1)];
            }
            else if (inputImage != null) t = inputImage;
            if (t != null) GUI.DrawTexture(r, t, ScaleMode.ScaleToFit, false);
            else GUI.Label(r, "  no input", EditorStyles.whiteLabel);
        }

        void DrawPreview()
        {
            Rect r = _previewView.contentRect;
            if (r.width < 4 || r.height < 4) return;
            if (Event.current.type != EventType.Repaint) return;
            if (_stage == null)
            {
                EditorGUI.DrawRect(r, new Color(0.12f, 0.12f, 0.12f));
                GUI.Label(r, character == null ? "  no character" : "  Initialize to drive " + character.name, EditorStyles.whiteLabel);
                return;
            }
            _stage.Render();
            GUI.DrawTexture(r, _stage.Target, ScaleMode.ScaleToFit, false);
        }

        void DrawDiagram()
        {
            Rect r = _diagramView.contentRect;
            if (r.width < 4 || r.height < 4) return;
            EditorGUI.DrawRect(r, new Color(0.16f, 0.16f, 0.16f));
            int n = _diagram.Length;
            if (n == 0)
            {
                GUI.Label(r, "  the frames appear here after Initialize", EditorStyles.whiteLabel);
                return;
            }
            float max = 1e-3f;
            for (int i = 0; i < n; i++) max = Mathf.Max(max, _diagram[i].Mean);
            float w = r.width / n;
            for (int i = 0; i < n; i++)
            {
                var row = _diagram[i];
                Color c = row.IsAdjusted ? new Color(0.9f, 0.2f, 0.2f) : row.IsKey ? new Color(0.25f, 0.85f, 0.3f) : Color.white;
                float h = Mathf.Max(2f, (r.height - 6f) * row.Mean / max);
                EditorGUI.DrawRect(new Rect(r.x + i * w, r.yMax - h, Mathf.Max(1f, w - (w > 3f ? 1f : 0f)), h), c);
            }
            float x = r.x + (_frame + 0.5f) * w;
            EditorGUI.DrawRect(new Rect(x - 1f, r.y, 2f, r.height), Color.red);

            Event e = Event.current;
            if ((e.type == EventType.MouseDown || e.type == EventType.MouseDrag) && r.Contains(e.mousePosition) && _clip != null)
            {
                _playback = Playback.None;
                Seek(Mathf.FloorToInt((e.mousePosition.x - r.x) / w));
                e.Use();
            }
        }

        // ---- messages --------------------------------------------------------------------

        void SetStatus(string s)
        {
            if (_status != null) _status.text = s;
        }

        void Fail(Exception e)
        {
            EditorUtility.ClearProgressBar();
            SetStatus("Error: " + e.Message);
            Debug.LogException(e);
        }

        // ---- video frames in the editor --------------------------------------------------

        /// <summary>Steps a hidden VideoPlayer through a clip one frame at a time (edit mode).</summary>
        sealed class VideoReader : IDisposable
        {
            public enum State { Waiting, Frame, Done }

            readonly GameObject _go;
            readonly VideoPlayer _player;
            long _ready = -1;
            long _last = -1;
            double _since;
            public readonly int MaxWidth;

            public double FrameRate { get { return _player.frameRate > 0 ? _player.frameRate : 30.0; } }
            public long FrameCount { get { return (long)_player.frameCount; } }

            public VideoReader(VideoClip clip, int maxWidth)
            {
                MaxWidth = maxWidth;
                _go = EditorUtility.CreateGameObjectWithHideFlags("BYOC video reader", HideFlags.HideAndDontSave, typeof(VideoPlayer));
                _player = _go.GetComponent<VideoPlayer>();
                _player.playOnAwake = false;
                _player.source = VideoSource.VideoClip;
                _player.clip = clip;
                _player.renderMode = VideoRenderMode.APIOnly;
                _player.audioOutputMode = VideoAudioOutputMode.None;
                _player.skipOnDrop = false;
                _player.waitForFirstFrame = true;
                _player.sendFrameReadyEvents = true;
                _player.frameReady += (source, index) => _ready = index;
                _player.prepareCompleted += source => { source.Pause(); source.StepForward(); };
                _player.Prepare();
                _since = EditorApplication.timeSinceStartup;
            }

            public State Poll(out Texture frame, out long index)
            {
                frame = null;
                index = -1;
                EditorApplication.QueuePlayerLoopUpdate();
                if (_ready > _last && _player.texture != null)
                {
                    index = _ready;
                    _last = _ready;
                    frame = _player.texture;
                    _since = EditorApplication.timeSinceStartup;
                    return State.Frame;
                }
                bool atEnd = _player.isPrepared && _last >= 0 && _last + 1 >= FrameCount;
                bool stalled = EditorApplication.timeSinceStartup - _since > 10.0;
                return atEnd || stalled ? State.Done : State.Waiting;
            }

            public void Next()
            {
                if (_last + 1 < FrameCount) _player.StepForward();
            }

            public void Dispose()
            {
                if (_go != null) Object.DestroyImmediate(_go);
            }
        }
    }
}
