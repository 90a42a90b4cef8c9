using System;
using System.IO;
using Byoc.Interop;
using UnityEngine;

namespace Byoc
{
    /// <summary>A .byoc adapter imported into the project (see the package's ByocAdapterImporter).
    /// The library loads adapters from files, so at run time the bytes are written once to
    /// temporaryCachePath and loaded from there.</summary>
    public sealed class ByocAdapterAsset : ScriptableObject
    {
        [SerializeField, HideInInspector] byte[] data = new byte[0];
        [SerializeField] string[] blendshapeNames = new string[0];
        [SerializeField] double testMae;
        [SerializeField] double baselineMae;
        [SerializeField] double zeroMae;
        [SerializeField] double ratio;
        [SerializeField] int finetunes;

        public byte[] Data { get { return data; } }
        public string[] BlendshapeNames { get { return (string[])blendshapeNames.Clone(); } }
        public double TestMae { get { return testMae; } }
        public double BaselineMae { get { return baselineMae; } }
        /// <summary>MAE of always predicting 0, and TestMae over the better of the two trivial predictors.</summary>
        public double ZeroMae { get { return zeroMae; } }
        public double Ratio { get { return ratio; } }
        public int Finetunes { get { return finetunes; } }

        /// <summary>Filled by the importer.</summary>
        public void SetData(byte[] bytes, string[] names, ByocAdapterMetrics metrics)
        {
            data = bytes ?? new byte[0];
            blendshapeNames = names ?? new string[0];
            testMae = metrics.TestMae;
            baselineMae = metrics.BaselineMae;
            zeroMae = metrics.ZeroMae;
            ratio = metrics.Ratio;
            finetunes = (int)metrics.Finetunes;
        }

        /// <summary>A file with these bytes (written on first use; its name carries a hash of them).</summary>
        public string MaterializePath()
        {
            if (data == null || data.Length == 0) throw new InvalidOperationException("adapter asset " + name + " holds no data (re-import the .byoc file)");
            string dir = Path.Combine(Application.temporaryCachePath, "byoc_adapters");
            string path = Path.Combine(dir, Sanitize(name) + "_" + Hash(data) + ".byoc");
            if (!File.Exists(path) || new FileInfo(path).Length != data.Length)
            {
                Directory.CreateDirectory(dir);
                string tmp = path + "." + Guid.NewGuid().ToString("N") + ".tmp";
                File.WriteAllBytes(tmp, data);
                if (File.Exists(path)) File.Delete(path);
                File.Move(tmp, path);
            }
            return path;
        }

        /// <summary>Loads the adapter (dispose it, or hand it to a component that does).</summary>
        public Adapter Load()
        {
            return Adapter.Load(MaterializePath());
        }

        static string Hash(byte[] b)
        {
            ulong h = 14695981039346656037UL; // FNV-1a 64
            for (int i = 0; i < b.Length; i++) { h ^= b[i]; h *= 1099511628211UL; }
            return h.ToString("x16");
        }

        internal static string Sanitize(string s)
        {
            if (string.IsNullOrEmpty(s)) return "adapter";
            var c = s.ToCharArray();
            for (int i = 0; i < c.Length; i++)
                if (!(char.IsLetterOrDigit(c[i]) || c[i] == '-' || c[i] == '_')) c[i] = '_';
            return new string(c);
        }
    }
}
