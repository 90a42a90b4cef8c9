using System;

namespace Byoc.Interop
{
    /// <summary>An editable clip: frames, keyframes, interpolation, adjustments, preference (byoc_clip).</summary>
    public sealed class Clip : IDisposable
    {
        readonly ClipHandle _handle;
        string[] _names;

        public ClipHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }

        Clip(ClipHandle h) { _handle = h; }

        internal static Clip Adopt(IntPtr p)
        {
            var h = new ClipHandle();
            h.Adopt(p);
            return new Clip(h);
        }

        public static ByocClipOptions DefaultOptions()
        {
            ByocLibrary.EnsureCompatible();
            ByocClipOptions o;
            ByocLibrary.Check(ByocNative.byoc_clip_options_default(out o), "byoc_clip_options_default");
            return o;
        }

        public static ByocRamp DefaultRamp()
        {
            ByocLibrary.EnsureCompatible();
            ByocRamp r;
            ByocLibrary.Check(ByocNative.byoc_ramp_default(out r), "byoc_ramp_default");
            return r;
        }

        /// <summary>An empty clip for the adapter's blendshapes (options null: the defaults).</summary>
        public static unsafe Clip Create(Adapter adapter, ByocClipOptions? options = null)
        {
            ByocLibrary.EnsureCompatible();
            if (adapter == null) throw new ArgumentNullException("adapter");
            IntPtr p;
            ByocStatus s;
            if (options.HasValue)
            {
                ByocClipOptions o = options.Value;
                s = ByocNative.byoc_clip_new(adapter.Handle, &o, out p);
            }
            else
            {
                s = ByocNative.byoc_clip_new(adapter.Handle, null, out p);
            }
            ByocLibrary.Check(s, "byoc_clip_new");
            return Adopt(p);
        }

        /// <summary>A clip from one picture's result, shaped by a ramp (null: the default).
        /// features (may be null) let adjustments become feedback samples.</summary>
        public static unsafe Clip FromImage(Adapter adapter, ByocFace face, float[] coefficients, float[] features = null,
            ByocClipOptions? options = null, ByocRamp? ramp = null)
        {
            ByocLibrary.EnsureCompatible();
            if (adapter == null) throw new ArgumentNullException("adapter");
            ByocClipOptions o = options.HasValue ? options.Value : default(ByocClipOptions);
            ByocRamp r = ramp.HasValue ? ramp.Value : default(ByocRamp);
            IntPtr p;
            fixed (float* c = coefficients)
            fixed (float* f = features)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_new_from_image(adapter.Handle, options.HasValue ? &o : null, ref face,
                    c, Sizes.Of(coefficients), f, Sizes.Of(features), ramp.HasValue ? &r : null, out p), "byoc_clip_new_from_image");
            }
            return Adopt(p);
        }

        /// <summary>Re-imports results written by ExportJson.</summary>
        public static Clip ImportJson(string path)
        {
            ByocLibrary.EnsureCompatible();
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_clip_import_json(Utf8.Required(path, "path"), out p), "byoc_clip_import_json");
            return Adopt(p);
        }

        /// <summary>Appends a frame at `time` seconds (increasing). A face that was not found makes
        /// the frame hold the last estimate. features (may be null) enable feedback for it.</summary>
        public unsafe void Push(double time, ByocFace face, float[] coefficients, float[] features = null)
        {
            fixed (float* c = coefficients)
            fixed (float* f = features)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_push(_handle, time, &face, c, Sizes.Of(coefficients), f, Sizes.Of(features)), "byoc_clip_push");
            }
        }

        /// <summary>Appends a frame without a face (it holds the last estimate).</summary>
        public unsafe void PushEmpty(double time)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_push(_handle, time, null, null, UIntPtr.Zero, null, UIntPtr.Zero), "byoc_clip_push");
        }

        public int FrameCount
        {
            get
            {
                UIntPtr n;
                ByocLibrary.Check(ByocNative.byoc_clip_frame_count(_handle, out n), "byoc_clip_frame_count");
                return Sizes.ToInt(n);
            }
        }

        public int BlendshapeCount
        {
            get
            {
                UIntPtr n;
                ByocLibrary.Check(ByocNative.byoc_clip_blendshape_count(_handle, out n), "byoc_clip_blendshape_count");
                return Sizes.ToInt(n);
            }
        }

        public unsafe string GetName(int index)
        {
            UIntPtr i = Sizes.U(index);
            return Utf8.Read((buf, len, needed) => ByocNative.byoc_clip_name(_handle, i, buf, len, needed), "byoc_clip_name");
        }

        /// <summary>Blendshape names in order (cached; a copy each call).</summary>
        public string[] Names
        {
            get
            {
                if (_names == null)
                {
                    int n = BlendshapeCount;
                    var names = new string[n];
                    for (int i = 0; i < n; i++) names[i] = GetName(i);
                    _names = names;
                }
                return (string[])_names.Clone();
            }
        }

        /// <summary>Index of a blendshape by name: exact, else case/separator-insensitive
        /// (BYOC_ERR_INVALID_ARGUMENT when there is none).</summary>
        public int BlendshapeIndex(string name)
        {
            UIntPtr i;
            ByocLibrary.Check(ByocNative.byoc_clip_blendshape_index(_handle, Utf8.Required(name, "name"), out i), "byoc_clip_blendshape_index");
            return Sizes.ToInt(i);
        }

        /// <summary>Time of frame `index` in seconds.</summary>
        public unsafe double FrameTime(int index)
        {
            double t;
            ByocLibrary.Check(ByocNative.byoc_clip_timing(_handle, Sizes.U(index), &t, null, null), "byoc_clip_timing");
            return t;
        }

        public unsafe void Timing(int index, out double time, out double duration, out double fps)
        {
            double t, d, f;
            ByocLibrary.Check(ByocNative.byoc_clip_timing(_handle, Sizes.U(index), &t, &d, &f), "byoc_clip_timing");
            time = t; duration = d; fps = f;
        }

        /// <summary>Duration in seconds (0 for an empty clip).</summary>
        public double Duration
        {
            get
            {
                if (FrameCount == 0) return 0;
                double t, d, f;
                Timing(0, out t, out d, out f);
                return d;
            }
        }

        /// <summary>Mean frame rate.</summary>
        public double Fps
        {
            get
            {
                if (FrameCount == 0) return 0;
                double t, d, f;
                Timing(0, out t, out d, out f);
                return f;
            }
        }

        /// <summary>Final coefficients (and head rotation x, y, z, w when rotation is not null) at `time`.</summary>
        public unsafe void Evaluate(double time, float[] coefficients, float[] rotation = null)
        {
            CheckRotation(rotation);
            fixed (float* c = coefficients)
            fixed (float* r = rotation)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_evaluate(_handle, time, c, Sizes.Of(coefficients), r), "byoc_clip_evaluate");
            }
        }

        /// <summary>Final coefficients and head rotation of frame `index`.</summary>
        public unsafe void FrameValues(int index, float[] coefficients, float[] rotation = null)
        {
            CheckRotation(rotation);
            fixed (float* c = coefficients)
            fixed (float* r = rotation)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_frame_values(_handle, Sizes.U(index), c, Sizes.Of(coefficients), r), "byoc_clip_frame_values");
            }
        }

        public float[] FrameValues(int index)
        {
            var v = new float[BlendshapeCount];
            FrameValues(index, v, null);
            return v;
        }

        /// <summary>The automatic (smoothed) estimate of frame `index`.</summary>
        public unsafe void AutoValues(int index, float[] coefficients)
        {
            fixed (float* c = coefficients)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_auto_values(_handle, Sizes.U(index), c, Sizes.Of(coefficients)), "byoc_clip_auto_values");
            }
        }

        static void CheckRotation(float[] rotation)
        {
            if (rotation != null && rotation.Length < 4) throw new ArgumentException("rotation holds x, y, z, w (4 values)", "rotation");
        }

        public void SetInterpolation(Interpolation interpolation)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_set_interpolation(_handle, interpolation), "byoc_clip_set_interpolation");
        }

        public void SetKeyEvery(int keyEvery)
        {
            if (keyEvery < 0) throw new ArgumentOutOfRangeException("keyEvery");
            ByocLibrary.Check(ByocNative.byoc_clip_set_key_every(_handle, (uint)keyEvery), "byoc_clip_set_key_every");
        }

        /// <summary>Re-smooths every frame's automatic estimate.</summary>
        public void SetSmoothing(ByocSmoothing smoothing)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_set_smoothing(_handle, ref smoothing), "byoc_clip_set_smoothing");
        }

        public void AddKey(int frame)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_add_key(_handle, Sizes.U(frame)), "byoc_clip_add_key");
        }

        public void RemoveKey(int frame)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_remove_key(_handle, Sizes.U(frame)), "byoc_clip_remove_key");
        }

        /// <summary>Sets blendshape `blendshape` of frame `frame` to `value` in [0, 1]; the frame
        /// becomes a keyframe. With a feedback log, the frame's features and adjusted coefficients
        /// are appended to it (fsynced) before this returns: the result says whether they were.
        /// If the log write fails, the clip is left as it was.</summary>
        public unsafe bool Adjust(int frame, int blendshape, float value, FeedbackLog log = null)
        {
            uint logged = 0;
            using (var l = new OptionalHandle(log == null ? null : log.Handle))
            {
                ByocLibrary.Check(ByocNative.byoc_clip_adjust(_handle, Sizes.U(frame), Sizes.U(blendshape), value, l.Pointer, &logged), "byoc_clip_adjust");
            }
            return logged != 0;
        }

        /// <summary>Reverts the last adjustment; false when there was none. Pass the feedback log
        /// the adjustment went to (may be null) so that its sample is retracted there too.</summary>
        public unsafe bool Undo(FeedbackLog log = null)
        {
            uint undone = 0;
            using (var l = new OptionalHandle(log == null ? null : log.Handle))
            {
                ByocLibrary.Check(ByocNative.byoc_clip_undo(_handle, l.Pointer, &undone), "byoc_clip_undo");
            }
            return undone != 0;
        }

        /// <summary>The preference: mean adjustment delta per blendshape (0 where never adjusted).</summary>
        public unsafe void Preference(float[] output)
        {
            fixed (float* p = output)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_preference(_handle, p, Sizes.Of(output)), "byoc_clip_preference");
            }
        }

        public float[] Preference()
        {
            var v = new float[BlendshapeCount];
            Preference(v);
            return v;
        }

        /// <summary>Adds the preference to every frame (clamped to [0, 1]); adjusted values stay.</summary>
        public void ApplyPreference()
        {
            ByocLibrary.Check(ByocNative.byoc_clip_apply_preference(_handle), "byoc_clip_apply_preference");
        }

        public void ClearPreference()
        {
            ByocLibrary.Check(ByocNative.byoc_clip_clear_preference(_handle), "byoc_clip_clear_preference");
        }

        /// <summary>The frame diagram into `rows` (at least FrameCount long).</summary>
        public unsafe void Diagram(ByocDiagramRow[] rows)
        {
            fixed (ByocDiagramRow* p = rows)
            {
                ByocLibrary.Check(ByocNative.byoc_clip_diagram(_handle, p, Sizes.Of(rows)), "byoc_clip_diagram");
            }
        }

        public ByocDiagramRow[] Diagram()
        {
            var rows = new ByocDiagramRow[FrameCount];
            if (rows.Length > 0) Diagram(rows);
            return rows;
        }

        /// <summary>JSON results (re-importable with ImportJson), written atomically.</summary>
        public void ExportJson(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_export_json(_handle, Utf8.Required(path, "path")), "byoc_clip_export_json");
        }

        /// <summary>Live Link Face CSV (ARKit-named clips only).</summary>
        public void ExportLiveLink(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_export_live_link(_handle, Utf8.Required(path, "path")), "byoc_clip_export_live_link");
        }

        /// <summary>A copy of the character's .glb at outPath with this clip as a glTF animation.</summary>
        public void ExportGlb(string characterGlb, string outPath)
        {
            ByocLibrary.Check(ByocNative.byoc_clip_export_glb(_handle, Utf8.Required(characterGlb, "characterGlb"), Utf8.Required(outPath, "outPath")), "byoc_clip_export_glb");
        }

        public void Dispose() { _handle.Dispose(); }
    }

    /// <summary>An append-only, fsynced log of the user's adjustments (byoc_feedback), for fine-tuning.</summary>
    public sealed class FeedbackLog : IDisposable
    {
        readonly FeedbackHandle _handle;
        public FeedbackHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }
        public string Path { get; private set; }

        FeedbackLog(FeedbackHandle h, string path) { _handle = h; Path = path; }

        /// <summary>Opens (or creates) a log for the clip's blendshapes.</summary>
        public static FeedbackLog Open(string path, Clip clip)
        {
            ByocLibrary.EnsureCompatible();
            if (clip == null) throw new ArgumentNullException("clip");
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_feedback_open(Utf8.Required(path, "path"), clip.Handle, out p), "byoc_feedback_open");
            var h = new FeedbackHandle();
            h.Adopt(p);
            return new FeedbackLog(h, path);
        }

        public void Dispose() { _handle.Dispose(); }
    }
}
