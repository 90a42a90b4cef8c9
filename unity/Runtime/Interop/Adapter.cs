using System;

namespace Byoc.Interop
{
    /// <summary>A per-character adapter: expression features -> blendshape coefficients (byoc_adapter).</summary>
    public sealed class Adapter : IDisposable
    {
        readonly AdapterHandle _handle;
        string[] _names;

        public AdapterHandle Handle { get { return _handle; } }
        public bool IsDisposed { get { return _handle.IsClosed; } }

        Adapter(AdapterHandle h) { _handle = h; }

        internal static Adapter Adopt(IntPtr p)
        {
            var h = new AdapterHandle();
            h.Adopt(p);
            return new Adapter(h);
        }

        /// <summary>Loads a .byoc file (BYOC_ERR_IO when it cannot be read, BYOC_ERR_FORMAT when corrupt).</summary>
        public static Adapter Load(string path)
        {
            ByocLibrary.EnsureCompatible();
            IntPtr p;
            ByocLibrary.Check(ByocNative.byoc_adapter_load(Utf8.Required(path, "path"), out p), "byoc_adapter_load");
            return Adopt(p);
        }

        /// <summary>Saves atomically (a crash leaves the old file or the new one).</summary>
        public void Save(string path)
        {
            ByocLibrary.Check(ByocNative.byoc_adapter_save(_handle, Utf8.Required(path, "path")), "byoc_adapter_save");
        }

        public int OutputCount
        {
            get
            {
                UIntPtr n;
                ByocLibrary.Check(ByocNative.byoc_adapter_output_count(_handle, out n), "byoc_adapter_output_count");
                return Sizes.ToInt(n);
            }
        }

        /// <summary>Blendshape name `index`, in output order.</summary>
        public unsafe string GetName(int index)
        {
            UIntPtr i = Sizes.U(index);
            return Utf8.Read((buf, len, needed) => ByocNative.byoc_adapter_name(_handle, i, buf, len, needed), "byoc_adapter_name");
        }

        /// <summary>All blendshape names in output order (read once, then cached; a copy each call).</summary>
        public string[] Names
        {
            get
            {
                if (_names == null)
                {
                    int n = OutputCount;
                    var names = new string[n];
                    for (int i = 0; i < n; i++) names[i] = GetName(i);
                    _names = names;
                }
                return (string[])_names.Clone();
            }
        }

        /// <summary>Coefficients from expression features (ByocNative.FeatureLength values) and head pose (yaw, pitch,
        /// roll degrees; null: straight on) into `output` (at least OutputCount long).</summary>
        public unsafe void Predict(float[] features, float[] pose, float[] output)
        {
            if (pose != null && pose.Length != 3) throw new ArgumentException("pose holds yaw, pitch, roll (3 values)", "pose");
            fixed (float* f = features)
            fixed (float* p = pose)
            fixed (float* o = output)
            {
                ByocLibrary.Check(ByocNative.byoc_adapter_predict(_handle, f, Sizes.Of(features), p, o, Sizes.Of(output)), "byoc_adapter_predict");
            }
        }

        public float[] Predict(float[] features, float[] pose)
        {
            var o = new float[OutputCount];
            Predict(features, pose, o);
            return o;
        }

        /// <summary>Test-split figures recorded at training (test MAE vs the mean-predictor baseline).</summary>
        public ByocAdapterMetrics Metrics
        {
            get
            {
                ByocAdapterMetrics m;
                ByocLibrary.Check(ByocNative.byoc_adapter_get_metrics(_handle, out m), "byoc_adapter_get_metrics");
                return m;
            }
        }

        /// <summary>Fine-tunes this adapter in place from a feedback log, rehearsing on `rehearsal`
        /// (may be null) so it does not forget. epochs 0: the library's default. Save it afterwards.</summary>
        public unsafe ByocFinetuneReport Finetune(string feedbackLogPath, DatasetBuilder rehearsal = null, uint epochs = 0)
        {
            ByocFinetuneReport r = default(ByocFinetuneReport);
            using (var d = new OptionalHandle(rehearsal == null ? null : rehearsal.Handle))
            {
                ByocLibrary.Check(ByocNative.byoc_adapter_finetune(_handle, Utf8.Required(feedbackLogPath, "feedbackLogPath"), d.Pointer, epochs, &r), "byoc_adapter_finetune");
            }
            return r;
        }

        public void Dispose() { _handle.Dispose(); }
    }
}
