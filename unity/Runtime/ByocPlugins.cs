using System;
using System.Collections.Generic;
using System.IO;
using UnityEngine;

namespace Byoc
{
    /// <summary>Where ONNX Runtime sits on each platform, so that the library is given its path
    /// explicitly (byoc_tracker_new's ort_library) instead of guessing from the process: in the
    /// Editor the package's Plugins/&lt;platform&gt;/ folder (or the project's
    /// Assets/Plugins/BYOC/&lt;platform&gt;/ for installs without the tarball's libraries), in
    /// players the folder Unity copies plugins to. Android loads it by name and iOS from the
    /// app's Frameworks folder. When no candidate exists the library's own search runs (next
    /// to libbyoc, then the model folder's lib/).</summary>
    public static class ByocPlugins
    {
        /// <summary>Folder under Assets/ that Window > BYOC > Set Up Native Library fills.</summary>
        public const string ProjectPluginsFolder = "Plugins/BYOC";

        /// <summary>Plugins/ subfolder and ONNX Runtime's file name per editor/desktop OS.</summary>
        public static void PlatformFolder(RuntimePlatform platform, out string folder, out string onnxRuntime)
        {
            switch (platform)
            {
                case RuntimePlatform.WindowsEditor:
                case RuntimePlatform.WindowsPlayer:
                    folder = "Windows/x86_64"; onnxRuntime = "onnxruntime.dll"; return;
                case RuntimePlatform.OSXEditor:
                case RuntimePlatform.OSXPlayer:
                    folder = "macOS"; onnxRuntime = "libonnxruntime.dylib"; return;
                case RuntimePlatform.Android:
                    folder = "Android/arm64-v8a"; onnxRuntime = "libonnxruntime.so"; return;
                case RuntimePlatform.IPhonePlayer:
                    folder = "iOS"; onnxRuntime = "onnxruntime.framework/onnxruntime"; return;
                default:
                    folder = "Linux/x86_64"; onnxRuntime = "libonnxruntime.so"; return;
            }
        }

        /// <summary>Where ONNX Runtime may be, best first. dataPath: Application.dataPath;
        /// packageRoot: the package's folder on disk (Editor; null in players). Pure: no Unity
        /// calls, so it can be tested outside Unity.</summary>
        public static List<string> OnnxRuntimeCandidates(RuntimePlatform platform, string dataPath, string packageRoot)
        {
            var c = new List<string>();
            string folder, file;
            PlatformFolder(platform, out folder, out file);
            switch (platform)
            {
                case RuntimePlatform.WindowsEditor:
                case RuntimePlatform.OSXEditor:
                case RuntimePlatform.LinuxEditor:
                    if (!string.IsNullOrEmpty(packageRoot)) c.Add(Join(packageRoot, "Plugins", folder, file));
                    if (!string.IsNullOrEmpty(dataPath)) c.Add(Join(dataPath, ProjectPluginsFolder, folder, file));
                    break;
                case RuntimePlatform.WindowsPlayer:
                case RuntimePlatform.LinuxPlayer:
                    // <Name>_Data/Plugins/x86_64/ (Unity 2019.3+), older players: <Name>_Data/Plugins/
                    c.Add(Join(dataPath, "Plugins", "x86_64", file));
                    c.Add(Join(dataPath, "Plugins", file));
                    break;
                case RuntimePlatform.OSXPlayer:
                    // dataPath is <Name>.app/Contents; plugins go to Contents/PlugIns
                    c.Add(Join(dataPath, "PlugIns", file));
                    c.Add(Join(dataPath, "Frameworks", file));
                    break;
                case RuntimePlatform.IPhonePlayer:
                    // dataPath is <Name>.app/Data; embedded frameworks are in <Name>.app/Frameworks
                    c.Add(Join(Path.GetDirectoryName(dataPath) ?? dataPath, "Frameworks", file));
                    break;
                default:
                    // Android: inside the APK, only the loader can find it (the library loads it by
                    // name); other platforms: the library's own search
                    break;
            }
            return c;
        }

        static string Join(params string[] parts)
        {
            string p = parts[0];
            for (int i = 1; i < parts.Length; i++) p = Path.Combine(p, parts[i]);
            return p.Replace('\\', '/');
        }

        /// <summary>The package's folder on disk in the Editor (Unity maps "Packages/name" for
        /// every kind of install), else null.</summary>
        public static string PackageRoot()
        {
#if UNITY_EDITOR
            try
            {
                string p = Path.GetFullPath("Packages/" + ByocModels.PackageName);
                return Directory.Exists(p) ? p : null;
            }
            catch (Exception)
            {
                return null;
            }
#else
            return null;
#endif
        }

        /// <summary>ONNX Runtime's path for this platform, or null (the library searches itself).
        /// Main thread (Application.dataPath).</summary>
        public static string OnnxRuntimePath()
        {
            foreach (string p in OnnxRuntimeCandidates(Application.platform, Application.dataPath, PackageRoot()))
                if (File.Exists(p)) return p;
            return null;
        }
    }
}
