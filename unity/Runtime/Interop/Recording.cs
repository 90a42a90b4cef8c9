using System;

namespace Byoc.Interop
{
    /// <summary>Which face a recording's clip is relative to (BYOC_CLIP_NEUTRAL_*).</summary>
    public enum ClipNeutral : uint
    {
        /// <summary>The per-coordinate median of the recording's faces (byoc animate's default).</summary>
        Auto = 0,
        /// <summary>The built-in generic face, nobody's in particular.</summary>
        Generic = 1,
        /// <summary>The face of one frame of the recording, a calibration frame.</summary>
        Frame = 2,
        /// <summary>A neutral stored earlier (Tracker.GetNeutral, NeutralStore).</summary>
        Stored = 3,
    }

    /// <summary>Frames on their way to a clip (byoc_recording): the one route from frames to a
    /// clip, the same as `byoc animate`. Frames are read raw by a tracker's base model (its own
    /// neutral, adapter and smoothing are not used); the clip is made with the recording's
    /// neutral and the clip options' smoothing.</summary>
    public sealed class Recording : IDisposable
    {
        readonly RecordingHandle _handle;

        public RecordingHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }

        Recording(RecordingHandle h) { _handle = h; }

        /// <summary>A recording for the adapter's clips. frame: the calibration frame of
        /// ClipNeutral.Frame; stored: the values of ClipNeutral.Stored (ByocNative.NeutralLength);
        /// options null: the clip defaults (no smoothing).</summary>
        public static unsafe Recording Create(Adapter adapter, ClipNeutral neutral, int frame = 0, float[] stored = null, ByocClipOptions? options = null)
        {
            ByocLibrary.EnsureCompatible();
            if (adapter == null) throw new ArgumentNullException("adapter");
            if (frame < 0) throw new ArgumentOutOfRangeException("frame");
            if (neutral == ClipNeutral.Stored && stored == null) throw new ArgumentNullException("stored");
            IntPtr p;
            ByocStatus s;
            ByocClipOptions o = options.HasValue ? options.Value : default(ByocClipOptions);
            fixed (float* v = stored)
            {
                UIntPtr n = (UIntPtr)(uint)(stored == null ? 0 : stored.Length);
                s = ByocNative.byoc_recording_new(adapter.Handle, (uint)neutral, (uint)frame, v, n, options.HasValue ? &o : null, out p);
            }
            ByocLibrary.Check(s, "byoc_recording_new");
            var h = new RecordingHandle();
            h.Adopt(p);
            return new Recording(h);
        }

        /// <summary>Tracks a frame taken at `time` seconds (never going backwards) with the
        /// tracker's base model and appends it; whether it has a face.</summary>
        public bool Push(Tracker tracker, ref ByocFrame frame, double time)
        {
            if (tracker == null) throw new ArgumentNullException("tracker");
            uint found;
            ByocLibrary.Check(ByocNative.byoc_recording_push(_handle, tracker.Handle, ref frame, time, out found), "byoc_recording_push");
            return found == 1;
        }

        /// <summary>The same from pixels in memory (stride in bytes).</summary>
        public bool Push(Tracker tracker, IntPtr data, long length, int width, int height, int stride, PixelFormat format, bool bottomUp, double time)
        {
            ByocFrame f = ByocFrame.Create(data, length, width, height, stride, format, bottomUp);
            return Push(tracker, ref f, time);
        }

        /// <summary>Maps the clip's estimates through a performer's range file (Tracker.SaveRange,
        /// `byoc range`); null clears it. A clip made with a range logs no fine-tuning feedback.</summary>
        public void SetRange(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_recording_set_range(_handle, Utf8.Z(path)), "byoc_recording_set_range");
        }

        /// <summary>Frames first .. first + count - 1 (push order) show the performer with a relaxed
        /// face turning their head: what a turn alone shows of their face is taken out of every frame,
        /// as the adapters' training renders have it taken out. count 0 clears it. Checked when the
        /// clip is made (Finish throws if the frames do not exist or fewer than 8 have a face).</summary>
        public void SetHeadTurns(int first, int count)
        {
            if (first < 0 || count < 0)
                throw new ArgumentOutOfRangeException(first < 0 ? "first" : "count", "frame numbers are 0 or more");
            ByocLibrary.Check(ByocNative.byoc_recording_set_head_turns(_handle, (uint)first, (uint)count), "byoc_recording_set_head_turns");
        }

        public int FrameCount { get { UIntPtr n, f; Counts(out n, out f); return Sizes.ToInt(n); } }
        public int FaceCount { get { UIntPtr n, f; Counts(out n, out f); return Sizes.ToInt(f); } }

        void Counts(out UIntPtr frames, out UIntPtr faces)
        {
            ByocLibrary.Check(ByocNative.byoc_recording_counts(_handle, out frames, out faces), "byoc_recording_counts");
        }

        /// <summary>The clip of the frames pushed (the recording stays usable).</summary>
        public unsafe Clip Finish()
        {
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_recording_finish(_handle, 0, null, out p), "byoc_recording_finish");
            return Clip.Adopt(p);
        }

        /// <summary>A one-picture recording as a 0 -> peak -> 0 clip (ramp null: the default).</summary>
        public unsafe Clip FinishPicture(ByocRamp? ramp = null)
        {
            IntPtr p;
            ByocRamp r = ramp.HasValue ? ramp.Value : default(ByocRamp);
            ByocLibrary.Check(ByocNative.byoc_recording_finish(_handle, 1, ramp.HasValue ? &r : null, out p), "byoc_recording_finish");
            return Clip.Adopt(p);
        }

        public void Dispose()
        {
            _handle.Dispose();
        }
    }
}
