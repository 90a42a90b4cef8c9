using System;
using System.Collections;
using System.IO;
using UnityEngine;
using UnityEngine.Networking;

namespace Byoc
{
    /// <summary>Where the base model files (models/*.onnx, face_indices.json, manifest.json) are.
    /// In order: an explicit folder; StreamingAssets/BYOC (players and the Editor); on Android a
    /// copy in persistentDataPath (StreamingAssets sit inside the APK, out of native reach: call
    /// Prepare first); in the Editor the package's own Models~ folder; else null, which lets the
    /// library search itself (BYOC_HOME, a byoc/ folder next to the plugin, ...).</summary>
    public static class ByocModels
    {
        public const string PackageName = "com.byoc.facial-animation";
        /// <summary>Folder under StreamingAssets (and persistentDataPath on Android).</summary>
        public const string FolderName = "BYOC";
        /// <summary>The files of a provisioned model folder, relative to it.</summary>
        public static readonly string[] Files =
        {
            "manifest.json",
            "face_indices.json",
            "models/face_blendshapes.onnx",
            "models/face_detector.onnx",
            "models/face_landmarks_v2.onnx",
        };

        /// <summary>What the library itself requires of a model folder.</summary>
        public static bool IsModelFolder(string dir)
        {
            return !string.IsNullOrEmpty(dir) && Directory.Exists(Path.Combine(dir, "models")) && File.Exists(Path.Combine(dir, "manifest.json"));
        }

        /// <summary>True when dst holds every model file and the same manifest.json as src (the
        /// manifest records the models' versions and hashes). Pure System.IO.</summary>
        public static bool SameModels(string src, string dst)
        {
            if (!IsModelFolder(src) || !IsModelFolder(dst)) return false;
            foreach (string f in Files)
                if (!File.Exists(Path.Combine(dst, f))) return false;
            return File.ReadAllText(Path.Combine(src, "manifest.json")) == File.ReadAllText(Path.Combine(dst, "manifest.json"));
        }

        /// <summary>The package's Models~ folder (Editor only; null elsewhere or when absent).</summary>
        public static string PackageModelsFolder()
        {
#if UNITY_EDITOR
            try
            {
                string p = Path.GetFullPath("Packages/" + PackageName + "/Models~");
                return IsModelFolder(p) ? p : null;
            }
            catch (Exception)
            {
                return null;
            }
#else
            return null;
#endif
        }

        static string AndroidCopy { get { return Path.Combine(Application.persistentDataPath, FolderName); } }

        /// <summary>True when Resolve needs Prepare to have run first (Android players).</summary>
        public static bool NeedsPreparation
        {
            get { return Application.platform == RuntimePlatform.Android && !IsModelFolder(AndroidCopy); }
        }

        /// <summary>The model folder to pass to Tracker.Open / DatasetBuilder.Create, or null for
        /// the library's own search. Main thread only (Application paths).</summary>
        public static string Resolve(string explicitFolder = null)
        {
            if (!string.IsNullOrEmpty(explicitFolder))
            {
                string p = Path.IsPathRooted(explicitFolder) ? explicitFolder : Path.Combine(Application.streamingAssetsPath, explicitFolder);
                return p;
            }
            if (Application.platform == RuntimePlatform.Android)
                return IsModelFolder(AndroidCopy) ? AndroidCopy : null;
            string streaming = Path.Combine(Application.streamingAssetsPath, FolderName);
            if (IsModelFolder(streaming)) return streaming;
            return PackageModelsFolder();
        }

        /// <summary>On Android copies StreamingAssets/BYOC out of the APK into persistentDataPath
        /// (once per manifest); elsewhere it finishes at once. Run it as a coroutine.</summary>
        public static IEnumerator Prepare(Action<string> onError = null)
        {
            if (Application.platform != RuntimePlatform.Android) yield break;
            string manifestSrc = Application.streamingAssetsPath + "/" + FolderName + "/manifest.json";
            string manifest = null;
            using (var r = UnityWebRequest.Get(manifestSrc))
            {
                yield return r.SendWebRequest();
                if (r.result != UnityWebRequest.Result.Success)
                {
                    if (onError != null) onError("BYOC models missing from StreamingAssets/" + FolderName + ": " + r.error);
                    yield break;
                }
                manifest = r.downloadHandler.text;
            }
            string dst = AndroidCopy;
            string stampFile = Path.Combine(dst, "manifest.json");
            if (File.Exists(stampFile) && File.ReadAllText(stampFile) == manifest) yield break;
            // manifest.json is written last: a folder with it is complete
            foreach (string f in Files)
            {
                if (f == "manifest.json") continue;
                using (var r = UnityWebRequest.Get(Application.streamingAssetsPath + "/" + FolderName + "/" + f))
                {
                    yield return r.SendWebRequest();
                    if (r.result != UnityWebRequest.Result.Success)
                    {
                        if (onError != null) onError("cannot read " + f + " from StreamingAssets/" + FolderName + ": " + r.error);
                        yield break;
                    }
                    string path = Path.Combine(dst, f);
                    Directory.CreateDirectory(Path.GetDirectoryName(path));
                    File.WriteAllBytes(path, r.downloadHandler.data);
                }
            }
            File.WriteAllText(stampFile, manifest);
        }
    }
}
