using System;
using System.IO;
using Byoc.Interop;
using UnityEngine;

namespace Byoc
{
    /// <summary>Persists a user's calibrated neutral face (byoc_tracker_get_neutral, ByocNative.NeutralLength floats)
    /// under Application.persistentDataPath/BYOC/, one file per user id. The file records the ABI version it
    /// was made with: a neutral of another version (e.g. from an earlier landmark model) is not loaded, and the
    /// user calibrates again.</summary>
    public static class NeutralStore
    {
        static readonly byte[] Magic = { (byte)'B', (byte)'Y', (byte)'O', (byte)'C', (byte)'N', (byte)'T', (byte)'R', (byte)'2' };

        /// <summary>The file for a user (main thread: uses Application.persistentDataPath).</summary>
        public static string PathFor(string userId)
        {
            return Path.Combine(Path.Combine(Application.persistentDataPath, ByocModels.FolderName), "neutral_" + ByocAdapterAsset.Sanitize(string.IsNullOrEmpty(userId) ? "default" : userId) + ".bin");
        }

        /// <summary>Writes atomically (a temporary file, then a rename).</summary>
        public static void Save(string path, float[] neutral)
        {
            if (neutral == null) throw new ArgumentNullException("neutral");
            Directory.CreateDirectory(Path.GetDirectoryName(path));
            string tmp = path + ".tmp";
            using (var w = new BinaryWriter(File.Create(tmp)))
            {
                w.Write(Magic);
                w.Write(ByocNative.BYOC_ABI_VERSION);
                w.Write(neutral.Length);
                for (int i = 0; i < neutral.Length; i++) w.Write(neutral[i]);
            }
            if (File.Exists(path)) File.Delete(path);
            File.Move(tmp, path);
        }

        /// <summary>The saved neutral, or null when there is none or the file is not one.</summary>
        public static float[] Load(string path)
        {
            if (!File.Exists(path)) return null;
            try
            {
                using (var r = new BinaryReader(File.OpenRead(path)))
                {
                    byte[] m = r.ReadBytes(Magic.Length);
                    if (m.Length != Magic.Length) return null;
                    for (int i = 0; i < Magic.Length; i++) if (m[i] != Magic[i]) return null;
                    if (r.ReadUInt32() != ByocNative.BYOC_ABI_VERSION) return null;
                    int n = r.ReadInt32();
                    if (n <= 0 || n > 1 << 20) return null;
                    var v = new float[n];
                    for (int i = 0; i < n; i++) v[i] = r.ReadSingle();
                    return v;
                }
            }
            catch (IOException)
            {
                return null;
            }
        }

        public static void Delete(string path)
        {
            if (File.Exists(path)) File.Delete(path);
        }
    }
}
