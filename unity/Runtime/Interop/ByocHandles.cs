// One SafeHandle per handle kind of the C ABI. ReleaseHandle calls the matching
// byoc_x_free; the native side also ignores NULL and double frees, so disposing twice,
// or disposing and then letting the finalizer run, is safe.
using System;
using System.Runtime.InteropServices;

namespace Byoc.Interop
{
    /// <summary>Keeps IL2CPP's linker from stripping members the marshaller or native code needs
    /// (Unity honours any attribute named PreserveAttribute). Internal: a public one would
    /// make [Preserve] ambiguous (CS0104) in every script that also uses UnityEngine.Scripting.</summary>
    [AttributeUsage(AttributeTargets.All, Inherited = false)]
    internal sealed class PreserveAttribute : Attribute { }

    /// <summary>Base of the handle types: zero is invalid, the library owns the memory.</summary>
    public abstract class ByocHandle : SafeHandle
    {
        [Preserve]
        protected ByocHandle() : base(IntPtr.Zero, true) { }

        public override bool IsInvalid { get { return handle == IntPtr.Zero; } }

        /// <summary>Takes ownership of a pointer a byoc_x_new call returned.</summary>
        internal void Adopt(IntPtr pointer)
        {
            SetHandle(pointer);
        }
    }

    public sealed class TrackerHandle : ByocHandle
    {
        [Preserve] public TrackerHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_tracker_free(handle); return true; }
    }

    public sealed class AdapterHandle : ByocHandle
    {
        [Preserve] public AdapterHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_adapter_free(handle); return true; }
    }

    public sealed class ClipHandle : ByocHandle
    {
        [Preserve] public ClipHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_clip_free(handle); return true; }
    }

    public sealed class RecordingHandle : ByocHandle
    {
        [Preserve] public RecordingHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_recording_free(handle); return true; }
    }

    public sealed class DatasetHandle : ByocHandle
    {
        [Preserve] public DatasetHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_dataset_free(handle); return true; }
    }

    public sealed class TrainerHandle : ByocHandle
    {
        [Preserve] public TrainerHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_trainer_free(handle); return true; }
    }

    public sealed class FeedbackHandle : ByocHandle
    {
        [Preserve] public FeedbackHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_feedback_free(handle); return true; }
    }

    public sealed class BindingHandle : ByocHandle
    {
        [Preserve] public BindingHandle() { }
        protected override bool ReleaseHandle() { ByocNative.byoc_binding_free(handle); return true; }
    }

    /// <summary>Passes an optional handle as a raw pointer (IntPtr.Zero for null), keeping it
    /// alive for the call: <c>using (var h = new OptionalHandle(x)) native(h.Pointer)</c>.</summary>
    internal struct OptionalHandle : IDisposable
    {
        readonly SafeHandle _handle;
        bool _added;
        public readonly IntPtr Pointer;

        public OptionalHandle(SafeHandle handle)
        {
            _handle = handle;
            _added = false;
            Pointer = IntPtr.Zero;
            if (handle != null)
            {
                if (handle.IsClosed) throw new ObjectDisposedException(handle.GetType().Name);
                handle.DangerousAddRef(ref _added);
                Pointer = handle.DangerousGetHandle();
            }
        }

        public void Dispose()
        {
            if (_added)
            {
                _handle.DangerousRelease();
                _added = false;
            }
        }
    }
}
