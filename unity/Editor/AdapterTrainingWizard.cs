using System;
using System.Diagnostics;
using System.IO;
using Byoc.Interop;
using UnityEditor;
using UnityEngine;
using Debug = UnityEngine.Debug;

namespace Byoc.EditorTools
{
    /// <summary>Trains an adapter for a character: renders it offscreen with a front camera (first
    /// the rest pose, then one random expression per sample as the library picks them), lets the
    /// base model read each render, trains the adapter stepwise (EditorApplication.update; the
    /// progress bar can cancel), shows the test figures against the better trivial predictor and saves
    /// the .byoc into the project. Also fine-tunes an adapter from the toolkit's feedback log.</summary>
    public sealed class AdapterTrainingWizard : EditorWindow
    {
        [SerializeField] GameObject character;
        [SerializeField] int samples = 3000;
        [SerializeField] int resolution = 256;
        [SerializeField] int seed = 1;
        [SerializeField] float framing = 1.35f;
        [SerializeField] int hidden = 256;
        [SerializeField] int maxEpochs = 0;
        [SerializeField] int patience = 0;
        [SerializeField] float learningRate = 0f;
        [SerializeField] bool useFaceLibrary = true;
        // below 0: not chosen yet (the library's default is loaded)
        [SerializeField] float mediapipePrior = -1f;
        [SerializeField] bool priorInLoss = false;
        [SerializeField] bool mirrorImages = true;
        [SerializeField] ByocAdapterAsset finetuneAdapter;
        [SerializeField] string feedbackLog = "";
        [SerializeField] int finetuneEpochs = 0;

        enum Stage { Idle, Rendering, Training, Done }
        Stage _stage = Stage.Idle;
        CharacterStage _render;
        DatasetBuilder _dataset;
        Trainer _trainer;
        Adapter _result;
        float[] _coefficients;
        int _next;
        int _found;
        ByocTrainProgress _progress;
        ByocAdapterMetrics _metrics;
        int _libraryFaces;
        /// <summary>How many blendshapes the mesh shows moving the face; -1 when what they do is
        /// read from the renders instead (the mesh could not be pinned under the face).</summary>
        int _meshShapes = -1;
        // blendshapes never drawn ("name: why"): not expressions by their names
        string[] _leftOut = new string[0];
        string _message = "";
        Texture2D _preview;
        bool _optionsLoaded;
        Vector2 _scroll;

        [MenuItem("Window/BYOC/Adapter Training Wizard")]
        public static void Open()
        {
            GetWindow<AdapterTrainingWizard>("BYOC Adapter Training").Show();
        }

        void OnDisable()
        {
            EditorApplication.update -= Step;
            EditorUtility.ClearProgressBar();
            DisposeAll(true);
        }

        void LoadDefaults()
        {
            if (_optionsLoaded) return;
            _optionsLoaded = true;
            try
            {
                var o = Trainer.DefaultOptions();
                if (maxEpochs <= 0) maxEpochs = (int)o.MaxEpochs;
                if (patience <= 0) patience = (int)o.Patience;
                if (learningRate <= 0f) learningRate = o.LearningRate;
                if (hidden <= 0) hidden = (int)o.Hidden;
                if (mediapipePrior < 0f) mediapipePrior = o.MediapipePrior;
            }
            catch (Exception e)
            {
                _message = "The BYOC native library is not usable: " + e.Message;
            }
        }

        void OnGUI()
        {
            LoadDefaults();
            _scroll = EditorGUILayout.BeginScrollView(_scroll);
            EditorGUILayout.LabelField("1. Character", EditorStyles.boldLabel);
            using (new EditorGUI.DisabledScope(_stage == Stage.Rendering || _stage == Stage.Training))
            {
                character = (GameObject)EditorGUILayout.ObjectField("Character", character, typeof(GameObject), true);
                samples = Mathf.Max(50, EditorGUILayout.IntField(new GUIContent("Samples", "Renders of random expressions (the CLI uses 10,000)"), samples));
                resolution = Mathf.Clamp(EditorGUILayout.IntField("Render size (px)", resolution), 64, 2048);
                framing = EditorGUILayout.Slider(new GUIContent("Framing margin", "Picture size relative to the face"), framing, 1.05f, 3f);
                seed = EditorGUILayout.IntField("Seed", seed);
                EditorGUILayout.LabelField("Training", EditorStyles.boldLabel);
                hidden = Mathf.Max(1, EditorGUILayout.IntField("Hidden width", hidden));
                maxEpochs = Mathf.Max(1, EditorGUILayout.IntField("Max epochs", maxEpochs));
                patience = Mathf.Max(1, EditorGUILayout.IntField("Patience (epochs)", patience));
                learningRate = Mathf.Max(1e-6f, EditorGUILayout.FloatField("Learning rate", learningRate));
                useFaceLibrary = EditorGUILayout.Toggle(new GUIContent("Face library",
                    "Also train on other faces' renders (the face library: in the package's Models~/faces, or made by `make library` or `byoc faces`), so the adapter has seen more than one face"), useFaceLibrary);
                mediapipePrior = EditorGUILayout.Slider(new GUIContent("MediaPipe prior",
                    "Weight of MediaPipe's own blendshape scores in the outputs with ARKit names (0: the adapter alone). They read real people as MediaPipe was trained to; the adapter's part is learnt from renders"), Mathf.Max(0f, mediapipePrior), 0f, 1f);
                priorInLoss = EditorGUILayout.Toggle(new GUIContent("Train through the prior",
                    "Train the adapter on the mixed output, so it learns what MediaPipe's scores miss. With the face library and a prior of 0.75 it read a captured real performance better and renders of other faces worse (the project README's \"Training through the prior\")"), priorInLoss);
                mirrorImages = EditorGUILayout.Toggle(new GUIContent("Mirror images",
                    "Also train on the left-right mirror image of every render, its Left/Right blendshapes swapped (paired by name, checked against where each acts on the mesh), so the adapter has seen both sides of every one-sided expression. When the mesh cannot be used the pairs go by name alone (_L/_R, Left/Right): then turn it off for a character with one-sided shapes that have no side in their names"), mirrorImages);
                if (character != null)
                {
                    int shapes = 0;
                    foreach (var r in character.GetComponentsInChildren<SkinnedMeshRenderer>(true))
                        if (r.sharedMesh != null) shapes += r.sharedMesh.blendShapeCount;
                    EditorGUILayout.HelpBox(shapes + " blendshapes on " + character.name + "'s meshes.", shapes > 0 ? MessageType.Info : MessageType.Warning);
                }
                if (GUILayout.Button("Render and train", GUILayout.Height(28))) StartTraining();
            }
            if (_preview != null)
            {
                Rect r = GUILayoutUtility.GetRect(160, 160, GUILayout.ExpandWidth(false));
                GUI.DrawTexture(r, _preview, ScaleMode.ScaleToFit, false);
            }
            if (_stage == Stage.Rendering) EditorGUILayout.LabelField("Rendering sample " + _next + " / " + samples + " (faces found: " + _found + ")");
            if (_stage == Stage.Training) EditorGUILayout.LabelField("Epoch " + _progress.Epoch + " / " + _progress.MaxEpochs + ", validation MAE " + _progress.ValMae.ToString("0.0000"));

            if (_stage == Stage.Done && _result != null)
            {
                EditorGUILayout.Space();
                EditorGUILayout.LabelField("2. Result", EditorStyles.boldLabel);
                EditorGUILayout.HelpBox(MetricsText.Describe(_metrics) + "\nTrained with " + _libraryFaces + " face library faces beside the character's renders; what its blendshapes do " +
                    (_meshShapes >= 0 ? "was measured on the mesh (" + _meshShapes + " move the face)." : "was read from the renders (the mesh could not be used: see the Console).") +
                    (_leftOut.Length > 0 ? "\nNever drawn (always 0): " + string.Join("; ", _leftOut) + "." : ""), _metrics.Ratio < 1.0 ? MessageType.Info : MessageType.Warning);
                if (GUILayout.Button("Save adapter...")) SaveResult();
            }

            EditorGUILayout.Space();
            EditorGUILayout.LabelField("3. Fine-tune from feedback", EditorStyles.boldLabel);
            using (new EditorGUI.DisabledScope(_stage == Stage.Rendering || _stage == Stage.Training))
            {
                var before = finetuneAdapter;
                finetuneAdapter = (ByocAdapterAsset)EditorGUILayout.ObjectField("Adapter", finetuneAdapter, typeof(ByocAdapterAsset), false);
                if (finetuneAdapter != before && finetuneAdapter != null) feedbackLog = ByocEditorUtil.FeedbackLogPath(finetuneAdapter);
                using (new EditorGUILayout.HorizontalScope())
                {
                    feedbackLog = EditorGUILayout.TextField("Feedback log", feedbackLog);
                    if (GUILayout.Button("...", GUILayout.Width(28)))
                    {
                        string p = EditorUtility.OpenFilePanel("Feedback log", Path.GetDirectoryName(string.IsNullOrEmpty(feedbackLog) ? ByocEditorUtil.ProjectRoot + "/" : feedbackLog), "jsonl");
                        if (!string.IsNullOrEmpty(p)) feedbackLog = p;
                    }
                }
                finetuneEpochs = Mathf.Max(0, EditorGUILayout.IntField(new GUIContent("Epochs", "0: the library's default"), finetuneEpochs));
                if (GUILayout.Button("Fine-tune and save")) Finetune();
            }
            if (!string.IsNullOrEmpty(_message)) EditorGUILayout.HelpBox(_message, MessageType.None);
            EditorGUILayout.EndScrollView();
        }

        // ---- training ----------------------------------------------------------------------

        void StartTraining()
        {
            if (character == null) { _message = "Pick a character (a GameObject with SkinnedMeshRenderers)."; return; }
            try
            {
                DisposeAll(true);
                _render = new CharacterStage(character, resolution, resolution, framing, null, 1f);
                string[] names = _render.MeshBlendshapeNames;
                if (names.Length == 0) throw new InvalidOperationException(character.name + " has no blendshapes.");
                _dataset = DatasetBuilder.Create(character.name, names, samples, (ulong)seed, ByocEditorUtil.ModelsFolder(), ByocPlugins.OnnxRuntimePath());
                _coefficients = new float[names.Length];
                _leftOut = _dataset.LeftOut();
                foreach (var l in _leftOut) Debug.Log("BYOC: left out " + l);
                // the rest pose: every weight 0, the samples' neutral
                _render.SetCoefficients(_coefficients);
                _dataset.SetRest(_render.RenderAndRead(), _render.Width, _render.Height);
                _preview = _render.LastPicture();
                // what each blendshape does to the face, on the mesh under the rest landmarks:
                // the face library's faces of other names are read by it, the sides checked by it
                _meshShapes = SetMesh();
                _next = 0;
                _found = 0;
                _stage = Stage.Rendering;
                _message = "Rendering " + samples + " expressions of " + character.name + " (" + names.Length + " blendshapes" +
                    (_leftOut.Length > 0 ? "; " + _leftOut.Length + " never drawn, not expressions by their names: see the Console" : "") + ")...";
                EditorApplication.update -= Step;
                EditorApplication.update += Step;
            }
            catch (Exception e)
            {
                Fail(e);
            }
        }

        void Step()
        {
            try
            {
                if (_stage == Stage.Rendering) StepRendering();
                else if (_stage == Stage.Training) StepTraining();
                else EditorApplication.update -= Step;
            }
            catch (Exception e)
            {
                Fail(e);
            }
        }

        void StepRendering()
        {
            var sw = Stopwatch.StartNew();
            while (_next < samples && sw.ElapsedMilliseconds < 60)
            {
                _dataset.Sample(_next, _coefficients);
                _render.SetCoefficients(_coefficients);
                if (_dataset.Add(_render.RenderAndRead(), _render.Width, _render.Height, _coefficients)) _found++;
                _next++;
            }
            if (_next % 50 < 5) _preview = _render.LastPicture();
            if (EditorUtility.DisplayCancelableProgressBar("BYOC: rendering " + character.name,
                "Sample " + _next + " / " + samples + ", faces found " + _found, _next / (float)samples))
            {
                Cancel("Rendering cancelled.");
                return;
            }
            Repaint();
            if (_next < samples) return;
            if (_found < samples / 2)
                Debug.LogWarning("BYOC: the base model found the face in only " + _found + " of " + _next + " renders; check the framing and lighting.");
            var options = Trainer.DefaultOptions();
            options.Hidden = (uint)hidden;
            options.MaxEpochs = (uint)maxEpochs;
            options.Patience = (uint)patience;
            options.LearningRate = learningRate;
            options.Seed = (ulong)seed;
            options.MediapipePrior = Mathf.Clamp01(mediapipePrior);
            options.PriorInLoss = priorInLoss ? 1u : 0u;
            options.Mirror = mirrorImages ? 1u : 0u;
            _libraryFaces = 0;
            string library = useFaceLibrary ? ByocEditorUtil.FaceLibraryFolder() : null;
            if (library != null) _libraryFaces = _dataset.AddFaceLibrary(library);
            else if (useFaceLibrary) Debug.LogWarning("BYOC: no face library found (the models folder's faces/, the package's Models~/faces, Library/BYOC/faces or BYOC_HOME/faces; `make library` or `byoc faces` builds one): training on " + character.name + "'s renders alone, so the adapter has seen one face only.");
            _trainer = Trainer.Create(_dataset, options);
            _render.Dispose();
            _render = null;
            _stage = Stage.Training;
        }

        void StepTraining()
        {
            var sw = Stopwatch.StartNew();
            do
            {
                _progress = _trainer.Step(1);
            } while (!_progress.IsDone && sw.ElapsedMilliseconds < 60);
            bool cancel = EditorUtility.DisplayCancelableProgressBar("BYOC: training the adapter",
                "Epoch " + _progress.Epoch + " / " + _progress.MaxEpochs + ", validation MAE " + _progress.ValMae.ToString("0.0000") +
                " (best " + _progress.BestValMae.ToString("0.0000") + "). Cancel keeps the best so far.",
                _progress.MaxEpochs > 0 ? _progress.Epoch / (float)_progress.MaxEpochs : 0f);
            Repaint();
            if (!_progress.IsDone && !cancel) return;
            // done, or stopped early: the best validation weights, evaluated on the test split
            _result = _trainer.Finish();
            _trainer.Dispose();
            _trainer = null;
            _metrics = _result.Metrics;
            _stage = Stage.Done;
            EditorApplication.update -= Step;
            EditorUtility.ClearProgressBar();
            _message = "Trained" + (cancel ? " (stopped early)" : "") + ". Save the adapter into the project.";
            Repaint();
        }

        void SaveResult()
        {
            string path = EditorUtility.SaveFilePanelInProject("Save adapter", (character != null ? character.name : "character") + ".byoc", "byoc", "The adapter for this character");
            if (string.IsNullOrEmpty(path)) return;
            try
            {
                _result.Save(ByocEditorUtil.FullPath(path));
                AssetDatabase.ImportAsset(path);
                var asset = AssetDatabase.LoadAssetAtPath<ByocAdapterAsset>(path);
                if (asset != null)
                {
                    EditorGUIUtility.PingObject(asset);
                    finetuneAdapter = asset;
                    feedbackLog = ByocEditorUtil.FeedbackLogPath(asset);
                    if (_dataset != null) _dataset.Save(ByocEditorUtil.DatasetPath(asset));
                }
                _message = "Saved " + path + ".";
            }
            catch (Exception e)
            {
                Fail(e);
            }
        }

        void Finetune()
        {
            if (finetuneAdapter == null) { _message = "Pick the adapter to fine-tune."; return; }
            if (string.IsNullOrEmpty(feedbackLog) || !File.Exists(feedbackLog)) { _message = "No feedback log at " + feedbackLog + " (adjust frames in the toolkit first)."; return; }
            string file = ByocEditorUtil.AdapterFile(finetuneAdapter);
            try
            {
                EditorUtility.DisplayProgressBar("BYOC", "Fine-tuning " + finetuneAdapter.name + " from " + Path.GetFileName(feedbackLog), 0.5f);
                string saved = ByocEditorUtil.DatasetPath(finetuneAdapter);
                using (var a = Adapter.Load(file))
                using (var stored = _dataset == null && Directory.Exists(saved) ? DatasetBuilder.Load(saved, ByocEditorUtil.ModelsFolder(), ByocPlugins.OnnxRuntimePath()) : null)
                {
                    // rehearse on this session's dataset, else on the one saved with the adapter
                    DatasetBuilder candidate = _dataset ?? stored;
                    DatasetBuilder rehearsal = candidate != null && SameNames(candidate.Names, a.Names) ? candidate : null;
                    ByocFinetuneReport r = a.Finetune(feedbackLog, rehearsal, (uint)finetuneEpochs);
                    a.Save(file);
                    _message = "Fine-tuned on " + r.FeedbackSamples + " feedback samples" +
                        (r.RehearsalSamples > 0 ? " (rehearsing " + r.RehearsalSamples + " dataset samples)" : "") +
                        ", " + r.Epochs + " epochs, final loss " + r.FinalLoss.ToString("0.0000") +
                        (r.TornTail != 0 ? "; the log's last line was torn and skipped" : "") + ". Saved " + Path.GetFileName(file) + ".";
                }
                AssetDatabase.ImportAsset(AssetDatabase.GetAssetPath(finetuneAdapter));
            }
            catch (Exception e)
            {
                Fail(e);
            }
            finally
            {
                EditorUtility.ClearProgressBar();
            }
        }

        static bool SameNames(string[] a, string[] b)
        {
            if (a.Length != b.Length) return false;
            for (int i = 0; i < a.Length; i++) if (a[i] != b[i]) return false;
            return true;
        }

        /// <summary>Gives the dataset the character's mesh as the rest render saw it; a mesh that
        /// cannot be pinned under the face (the library says why) leaves the renders to tell what
        /// the blendshapes do, as before.</summary>
        int SetMesh()
        {
            float[] screen, rest, deltas;
            try
            {
                _render.MeshUnderCamera(out screen, out rest, out deltas);
            }
            catch (Exception e)
            {
                // the renders still train the adapter: the mesh only refines the library's reading
                Debug.LogWarning("BYOC: " + character.name + "'s mesh could not be read (" + e.Message + "); what its blendshapes do is read from the renders.");
                return -1;
            }
            try
            {
                return _dataset.SetMesh(screen, rest, deltas, true);
            }
            catch (ByocException e)
            {
                if (e.Status != ByocStatus.InvalidArgument) throw;
                Debug.LogWarning("BYOC: " + character.name + "'s mesh is not used to tell what its blendshapes do (" + e.NativeMessage + "); they are read from the renders.");
                return -1;
            }
        }

        void Cancel(string why)
        {
            EditorApplication.update -= Step;
            EditorUtility.ClearProgressBar();
            DisposeAll(true);
            _message = why;
            Repaint();
        }

        void Fail(Exception e)
        {
            if (_stage == Stage.Rendering || _stage == Stage.Training) Cancel("Error: " + e.Message);
            else { EditorUtility.ClearProgressBar(); _message = "Error: " + e.Message; }
            Debug.LogException(e);
        }

        void DisposeAll(bool includingResult)
        {
            if (_render != null) { _render.Dispose(); _render = null; }
            if (_trainer != null) { _trainer.Dispose(); _trainer = null; }
            if (_dataset != null) { _dataset.Dispose(); _dataset = null; }
            if (includingResult && _result != null) { _result.Dispose(); _result = null; }
            _preview = null;
            _stage = Stage.Idle;
        }
    }
}
