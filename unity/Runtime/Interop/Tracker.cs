using System;
using System.Runtime.InteropServices;

namespace Byoc.Interop
{
    /// <summary>The base model plus an adapter, a neutral face and smoothing (byoc_tracker).
    /// One thread at a time per tracker (another thread gets BYOC_ERR_BUSY).</summary>
    public sealed class Tracker : IDisposable
    {
        readonly TrackerHandle _handle;
        float[] _coefficients = new float[0];
        float[] _features;
        float[] _landmarks;

        public TrackerHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }

        /// <summary>Coefficients of the last frame with a face (reused between calls; the adapter's
        /// output count long).</summary>
        public float[] Coefficients { get { return _coefficients; } }
        /// <summary>Expression features (ByocNative.FeatureLength) of the last frame with a face, when WantFeatures.</summary>
        public float[] Features { get { return _features; } }
        /// <summary>Landmarks (468 x xyz image pixels) of the last frame with a face, when WantLandmarks.</summary>
        public float[] Landmarks { get { return _landmarks; } }

        /// <summary>Also fill Features on Process (needed for clip feedback).</summary>
        public bool WantFeatures
        {
            get { return _features != null; }
            set { _features = value ? (_features ?? new float[ByocNative.FeatureLength]) : null; }
        }

        public bool WantLandmarks
        {
            get { return _landmarks != null; }
            set { _landmarks = value ? (_landmarks ?? new float[ByocNative.LandmarkLength]) : null; }
        }

        Tracker(TrackerHandle h) { _handle = h; }

        public static ByocTrackerOptions DefaultOptions()
        {
            ByocLibrary.EnsureCompatible();
            ByocTrackerOptions o;
            ByocLibrary.Check(ByocNative.byoc_tracker_options_default(out o), "byoc_tracker_options_default");
            return o;
        }

        /// <summary>Opens the base model. modelsDir: the folder with models/ and manifest.json
        /// (null: the library's search, BYOC_HOME first); ortLibrary: an explicit ONNX Runtime
        /// (null: next to libbyoc, then modelsDir/lib); options: null for the defaults.</summary>
        public static unsafe Tracker Open(string modelsDir = null, string ortLibrary = null, ByocTrackerOptions? options = null)
        {
            ByocLibrary.EnsureCompatible();
            IntPtr p;
            ByocStatus s;
            if (options.HasValue)
            {
                ByocTrackerOptions o = options.Value;
                s = ByocNative.byoc_tracker_new(Utf8.Z(modelsDir), Utf8.Z(ortLibrary), &o, out p);
            }
            else
            {
                s = ByocNative.byoc_tracker_new(Utf8.Z(modelsDir), Utf8.Z(ortLibrary), null, out p);
            }
            ByocLibrary.Check(s, "byoc_tracker_new");
            var h = new TrackerHandle();
            h.Adopt(p);
            return new Tracker(h);
        }

        /// <summary>Loads a copy of the adapter (null unloads). Smoothing restarts.</summary>
        public void SetAdapter(Adapter adapter)
        {
            using (var a = new OptionalHandle(adapter == null ? null : adapter.Handle))
            {
                ByocLibrary.Check(ByocNative.byoc_tracker_set_adapter(_handle, a.Pointer), "byoc_tracker_set_adapter");
            }
            int n = OutputCount;
            if (_coefficients.Length != n) _coefficients = new float[n];
        }

        /// <summary>How many coefficients Process writes (the loaded adapter's outputs).</summary>
        public int OutputCount
        {
            get
            {
                UIntPtr n;
                ByocLibrary.Check(ByocNative.byoc_tracker_output_count(_handle, out n), "byoc_tracker_output_count");
                return Sizes.ToInt(n);
            }
        }

        /// <summary>Processes one frame taken at `time` seconds (never going backwards). Fills
        /// Coefficients (and Features / Landmarks when wanted) when a face is found.</summary>
        public ByocFace Process(ref ByocFrame frame, double time)
        {
            return Process(ref frame, time, _coefficients, _landmarks, _features);
        }

        /// <summary>Process into the caller's buffers (landmarks / features may be null).</summary>
        public unsafe ByocFace Process(ref ByocFrame frame, double time, float[] coefficients, float[] landmarks, float[] features)
        {
            ByocFace face;
            fixed (float* c = coefficients)
            fixed (float* l = landmarks)
            fixed (float* f = features)
            {
                // A null or empty array pins to a null pointer with length 0: the library
                // accepts that when nothing is needed and reports BUFFER_TOO_SMALL otherwise.
                ByocLibrary.Check(ByocNative.byoc_tracker_process(_handle, ref frame, time, out face,
                    c, Sizes.Of(coefficients),
                    l, Sizes.Of(landmarks), f, Sizes.Of(features)), "byoc_tracker_process");
            }
            return face;
        }

        /// <summary>A frame at a pointer (pinned or native memory, e.g. a NativeArray), no copy.</summary>
        public ByocFace Process(IntPtr data, long length, int width, int height, int stride, PixelFormat format, bool bottomUp, double time)
        {
            ByocFrame f = ByocFrame.Create(data, length, width, height, stride, format, bottomUp);
            return Process(ref f, time);
        }

        /// <summary>A frame in a byte array (pinned for the call, no copy). stride 0: tightly packed.</summary>
        public unsafe ByocFace Process(byte[] pixels, int width, int height, int stride, PixelFormat format, bool bottomUp, double time)
        {
            if (pixels == null) throw new ArgumentNullException("pixels");
            if (stride == 0) stride = width * ByocFrame.BytesPerPixel(format);
            fixed (byte* p = pixels)
            {
                return Process((IntPtr)p, pixels.Length, width, height, stride, format, bottomUp, time);
            }
        }

        /// <summary>A frame in any blittable array (e.g. Unity's Color32[] from GetPixels32, which is
        /// RGBA8 bottom-up: format Rgba8, bottomUp true). Pinned with a GCHandle, no copy.</summary>
        public ByocFace Process(Array pixels, int width, int height, PixelFormat format, bool bottomUp, double time)
        {
            if (pixels == null) throw new ArgumentNullException("pixels");
            long bytes = (long)pixels.Length * Marshal.SizeOf(pixels.GetType().GetElementType());
            GCHandle pin = GCHandle.Alloc(pixels, GCHandleType.Pinned);
            try
            {
                return Process(pin.AddrOfPinnedObject(), bytes, width, height, width * ByocFrame.BytesPerPixel(format), format, bottomUp, time);
            }
            finally
            {
                pin.Free();
            }
        }

        /// <summary>Makes the last face seen the neutral (ask the user to relax first).</summary>
        public void Calibrate()
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_calibrate(_handle), "byoc_tracker_calibrate");
        }

        /// <summary>Back to the generic (or first-face) neutral and fresh tracking.</summary>
        public void Reset()
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_reset(_handle), "byoc_tracker_reset");
        }

        /// <summary>Copies the neutral face (ByocNative.NeutralLength values) into `output`; true when it came from
        /// the user's face (calibrated).</summary>
        public unsafe bool GetNeutral(float[] output)
        {
            uint calibrated = 0;
            fixed (float* p = output)
            {
                ByocLibrary.Check(ByocNative.byoc_tracker_get_neutral(_handle, p, Sizes.Of(output), &calibrated), "byoc_tracker_get_neutral");
            }
            return calibrated != 0;
        }

        public float[] GetNeutral(out bool calibrated)
        {
            var v = new float[ByocNative.NeutralLength];
            calibrated = GetNeutral(v);
            return v;
        }

        /// <summary>Restores a neutral saved with GetNeutral.</summary>
        public unsafe void SetNeutral(float[] neutral)
        {
            if (neutral == null) throw new ArgumentNullException("neutral");
            fixed (float* p = neutral)
            {
                ByocLibrary.Check(ByocNative.byoc_tracker_set_neutral(_handle, p, Sizes.Of(neutral)), "byoc_tracker_set_neutral");
            }
        }

        // ---- a performer's range (byoc_tracker_range_*) ----------------------------------

        /// <summary>The named expressions of a calibration take, in the order to ask for them:
        /// the name CaptureRange takes and the prompt to show the performer.</summary>
        public static unsafe RangeExpression[] RangeExpressions()
        {
            ByocLibrary.EnsureCompatible();
            int n = Sizes.ToInt(ByocNative.byoc_range_expression_count());
            var all = new RangeExpression[n];
            for (int i = 0; i < n; i++)
            {
                UIntPtr index = Sizes.U(i);
                string name = Utf8.Read((buf, len, needed) => ByocNative.byoc_range_expression(index, buf, len, needed, null, UIntPtr.Zero, null), "byoc_range_expression");
                string prompt = Utf8.Read((buf, len, needed) => ByocNative.byoc_range_expression(index, null, UIntPtr.Zero, null, buf, len, needed), "byoc_range_expression");
                all[i] = new RangeExpression(name, prompt);
            }
            return all;
        }

        /// <summary>Starts a calibration take for the loaded adapter (dropping one in progress).
        /// Then, for frames of the relaxed face and of named expressions: Process the frame and
        /// CaptureRange; end with FinishRange.</summary>
        public void BeginRange()
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_range_begin(_handle), "byoc_tracker_range_begin");
        }

        /// <summary>Adds the last frame processed to the take: expression null for the relaxed
        /// face, else a RangeExpression name made at weight in (0, 1] (1: as far as the performer can).</summary>
        public void CaptureRange(string expression, float weight = 1f)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_range_capture(_handle, Utf8.Z(expression), weight), "byoc_tracker_range_capture");
        }

        /// <summary>Ends the take (it needs a neutral frame); coefficients go through the range from
        /// the next frame on. Returns how many named blendshapes the take barely moved.</summary>
        public int FinishRange()
        {
            uint unread;
            ByocLibrary.Check(ByocNative.byoc_tracker_range_finish(_handle, out unread), "byoc_tracker_range_finish");
            return (int)unread;
        }

        /// <summary>Saves the range as JSON, atomically (the file `byoc animate --range` reads).</summary>
        public void SaveRange(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_range_save(_handle, Utf8.Required(path, "path")), "byoc_tracker_range_save");
        }

        /// <summary>Loads a saved range (for the loaded adapter's blendshapes); null clears it. A refused
        /// file changes nothing.</summary>
        public void LoadRange(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_range_load(_handle, Utf8.Z(path)), "byoc_tracker_range_load");
        }

        /// <summary>Whether coefficients go through a range.</summary>
        public bool HasRange { get { uint a, t; RangeState(out a, out t); return a != 0; } }
        /// <summary>Whether a calibration take is in progress.</summary>
        public bool IsTakingRange { get { uint a, t; RangeState(out a, out t); return t != 0; } }

        void RangeState(out uint active, out uint taking)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_range_state(_handle, out active, out taking), "byoc_tracker_range_state");
        }

        // ---- a performer's head turns (byoc_tracker_head_turns_*) -------------------------

        /// <summary>Starts a head-turn take (dropping one in progress): every face Process finds
        /// from then on is kept while the performer holds a relaxed face and turns their head (left
        /// and right, up and down, a tilt) for a few seconds; end with FinishHeadTurns.</summary>
        public void BeginHeadTurns()
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_begin(_handle), "byoc_tracker_head_turns_begin");
        }

        /// <summary>Ends the take: what the turns showed of the relaxed face is taken out of every
        /// frame from the next one on. It needs at least 8 faces; a refused take is kept.</summary>
        public unsafe HeadTurnResult FinishHeadTurns()
        {
            uint frames;
            var spread = new float[3];
            fixed (float* p = spread)
            {
                ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_finish(_handle, out frames, p, Sizes.Of(spread)), "byoc_tracker_head_turns_finish");
            }
            return new HeadTurnResult((int)frames, spread[0], spread[1], spread[2]);
        }

        /// <summary>Drops the head-turn calibration and a take in progress.</summary>
        public void ClearHeadTurns()
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_clear(_handle), "byoc_tracker_head_turns_clear");
        }

        /// <summary>Saves the head-turn calibration in use as JSON, atomically. It holds the
        /// performer's face at rest itself, so it loads against whichever neutral is in use then.</summary>
        public void SaveHeadTurns(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_save(_handle, Utf8.Required(path, "path")), "byoc_tracker_head_turns_save");
        }

        /// <summary>Uses a saved head-turn calibration; null clears it. A refused file changes nothing.</summary>
        public void LoadHeadTurns(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_load(_handle, Utf8.Z(path)), "byoc_tracker_head_turns_load");
        }

        /// <summary>Whether a head-turn calibration is in use.</summary>
        public bool HasHeadTurns { get { uint a, t, f; HeadTurnState(out a, out t, out f); return a != 0; } }
        /// <summary>Whether a head-turn take is in progress.</summary>
        public bool IsTakingHeadTurns { get { uint a, t, f; HeadTurnState(out a, out t, out f); return t != 0; } }
        /// <summary>How many faces the take in progress holds (0 without one).</summary>
        public int HeadTurnFrames { get { uint a, t, f; HeadTurnState(out a, out t, out f); return (int)f; } }

        void HeadTurnState(out uint active, out uint taking, out uint frames)
        {
            ByocLibrary.Check(ByocNative.byoc_tracker_head_turns_state(_handle, out active, out taking, out frames), "byoc_tracker_head_turns_state");
        }

        public void Dispose() { _handle.Dispose(); }
    }

    /// <summary>What a finished head-turn take was fitted from: its faces, and the spread
    /// (standard deviation, degrees) of each angle over them. An axis turned by less than about a
    /// degree is left uncorrected: ask the performer to turn further.</summary>
    public struct HeadTurnResult
    {
        public readonly int Frames;
        public readonly float YawSpread, PitchSpread, RollSpread;
        public HeadTurnResult(int frames, float yaw, float pitch, float roll) { Frames = frames; YawSpread = yaw; PitchSpread = pitch; RollSpread = roll; }
    }

    /// <summary>One named expression of a calibration take.</summary>
    public struct RangeExpression
    {
        public readonly string Name;
        public readonly string Prompt;
        public RangeExpression(string name, string prompt) { Name = name; Prompt = prompt; }
    }
}
