using System;
using System.IO;
using Byoc.Interop;
using UnityEngine;

namespace Byoc
{
    /// <summary>Persists a user's calibrated neutral face (byoc_tracker_get_neutral, ByocNative.NeutralLength floats)
    /// under Application.persistentDataPath/BYOC/, one file per user id. The file records the feature layout
    /// it was made with (ByocNative.BYOC_FEATURE_VERSION): a neutral of another layout (e.g. from an earlier
    /// landmark model) is not loaded, and the user calibrates again. A library update that keeps the layout
    /// keeps every saved neutral.</summary>
    public static class NeutralStore
    {
        static readonly byte[] Magic = { (byte)'B', (byte)'Y', (byte)'O', (byte)'C', (byte)'N', (byte)'T', (byte)'R', (byte)'3' };
        // Files of package versions up to ABI 6 recorded the ABI version instead; ABI 6's
        // neutrals are of feature layout 4.
        static readonly byte[] MagicAbi = { (byte)'B', (byte)'Y', (byte)'O', (byte)'C', (byte)'N', (byte)'T', (byte)'R', (byte)'2' };
        const uint LastAbiFile = 6, LayoutOfLastAbiFile = 4;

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
                w.Write(ByocNative.BYOC_FEATURE_VERSION);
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
                    uint version = r.ReadUInt32();
                    bool current = Same(m, Magic) && version == ByocNative.BYOC_FEATURE_VERSION;
                    bool legacy = Same(m, MagicAbi) && version == LastAbiFile && ByocNative.BYOC_FEATURE_VERSION == LayoutOfLastAbiFile;
                    if (!current && !legacy) return null;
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

        static bool Same(byte[] a, byte[] b)
        {
            if (a.Length != b.Length) return false;
            for (int i = 0; i < a.Length; i++) if (a[i] != b[i]) return false;
            return true;
        }

        public static void Delete(string path)
        {
            if (File.Exists(path)) File.Delete(path);
        }
    }
}
