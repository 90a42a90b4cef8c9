using System;
using System.Threading;

namespace Byoc.Interop
{
    /// <summary>A byoc_* call returned a status other than BYOC_OK. Carries the status and the
    /// library's own message (byoc_last_error of the calling thread).</summary>
    public class ByocException : Exception
    {
        public ByocStatus Status { get; private set; }
        /// <summary>The library's message, as it was right after the failing call.</summary>
        public string NativeMessage { get; private set; }
        /// <summary>The export that failed (e.g. "byoc_adapter_load").</summary>
        public string Function { get; private set; }

        public ByocException(ByocStatus status, string nativeMessage, string function)
            : base(Format(status, nativeMessage, function))
        {
            Status = status;
            NativeMessage = nativeMessage ?? "";
            Function = function ?? "";
        }

        static string Format(ByocStatus status, string message, string function)
        {
            string name = StatusName(status);
            string m = string.IsNullOrEmpty(message) ? "(no message)" : message;
            return string.IsNullOrEmpty(function)
                ? name + ": " + m
                : function + " failed with " + name + ": " + m;
        }

        /// <summary>The C name of a status, e.g. "BYOC_ERR_IO".</summary>
        public static string StatusName(ByocStatus s)
        {
            switch (s)
            {
                case ByocStatus.Ok: return "BYOC_OK";
                case ByocStatus.Null: return "BYOC_ERR_NULL";
                case ByocStatus.InvalidArgument: return "BYOC_ERR_INVALID_ARGUMENT";
                case ByocStatus.BufferTooSmall: return "BYOC_ERR_BUFFER_TOO_SMALL";
                case ByocStatus.Io: return "BYOC_ERR_IO";
                case ByocStatus.Format: return "BYOC_ERR_FORMAT";
                case ByocStatus.Runtime: return "BYOC_ERR_RUNTIME";
                case ByocStatus.Model: return "BYOC_ERR_MODEL";
                case ByocStatus.Inference: return "BYOC_ERR_INFERENCE";
                case ByocStatus.Image: return "BYOC_ERR_IMAGE";
                case ByocStatus.Tool: return "BYOC_ERR_TOOL";
                case ByocStatus.Panic: return "BYOC_ERR_PANIC";
                case ByocStatus.BadHandle: return "BYOC_ERR_BAD_HANDLE";
                case ByocStatus.Busy: return "BYOC_ERR_BUSY";
                case ByocStatus.State: return "BYOC_ERR_STATE";
                default: return "status " + (uint)s;
            }
        }
    }

    /// <summary>The native library is missing, incomplete, or of another ABI version.</summary>
    public sealed class ByocLibraryException : Exception
    {
        public ByocLibraryException(string message, Exception inner) : base(message, inner) { }
    }

    /// <summary>Library-wide calls: the ABI check done on first use, the last error.</summary>
    public static class ByocLibrary
    {
        static int s_checked; // 1 once byoc_abi_version() matched

        /// <summary>The ABI version the loaded library implements.</summary>
        public static uint NativeAbiVersion
        {
            get
            {
                try
                {
                    return ByocNative.byoc_abi_version();
                }
                catch (DllNotFoundException e)
                {
                    throw new ByocLibraryException(
                        "The BYOC native library (\"" + ByocNative.Lib + "\": libbyoc.so, byoc.dll or libbyoc.dylib) could not be loaded. " +
                        "Install the package's tarball (make unity-package; Plugins/platforms.json lists its platforms), or put the library in Plugins/<platform>/ " +
                        "with ONNX Runtime next to it (see the package README; for a git install on Linux: Window > BYOC > Set Up Native Library from Source). " +
                        "(" + e.Message + ")", e);
                }
                catch (EntryPointNotFoundException e)
                {
                    throw new ByocLibraryException(
                        "A library named \"" + ByocNative.Lib + "\" was loaded but it has no byoc_abi_version export: it is not libbyoc " +
                        "or it is too old. (" + e.Message + ")", e);
                }
            }
        }

        /// <summary>Checks once that byoc_abi_version() equals ByocNative.BYOC_ABI_VERSION;
        /// throws ByocLibraryException naming both versions otherwise. Every wrapper calls it.</summary>
        public static void EnsureCompatible()
        {
            if (Volatile.Read(ref s_checked) == 1) return;
            uint native = NativeAbiVersion;
            if (native != ByocNative.BYOC_ABI_VERSION)
            {
                throw new ByocLibraryException(
                    "BYOC ABI mismatch: the native library implements ABI version " + native +
                    " but these C# bindings were written for ABI version " + ByocNative.BYOC_ABI_VERSION +
                    ". Use the native library and the Unity package from the same build.", null);
            }
            Volatile.Write(ref s_checked, 1);
        }

        /// <summary>The calling thread's last error message (UTF-8, copied into a managed buffer).</summary>
        public static unsafe string LastError()
        {
            ulong needed = (ulong)ByocNative.byoc_last_error(null, UIntPtr.Zero);
            if (needed <= 1) return "";
            // The message cannot change between the two calls: it is per thread and only
            // failing calls set it.
            byte[] buf = new byte[needed];
            fixed (byte* p = buf)
            {
                needed = (ulong)ByocNative.byoc_last_error(p, (UIntPtr)(ulong)buf.Length);
            }
            int n = Array.IndexOf(buf, (byte)0);
            if (n < 0) n = buf.Length;
            return System.Text.Encoding.UTF8.GetString(buf, 0, n);
        }

        /// <summary>Throws a ByocException when status is not Ok (with the native message).</summary>
        public static void Check(ByocStatus status, string function)
        {
            if (status != ByocStatus.Ok)
                throw new ByocException(status, LastError(), function);
        }
    }
}
