using System;
using System.IO;
using UnityEditor;
using UnityEditor.Build;
using UnityEditor.Build.Reporting;
using UnityEngine;

namespace Byoc.EditorTools
{
    public static class ByocEditorUtil
    {
        public static string ProjectRoot { get { return Path.GetDirectoryName(Path.GetFullPath(Application.dataPath)); } }

        /// <summary>The absolute path of an asset path ("Assets/..." or "Packages/..."). Packages
        /// from a registry, git or a tarball live in Library/PackageCache (or anywhere, for disk
        /// installs), not under the project's Packages/ folder: their paths are mapped through
        /// the Package Manager, and otherwise left relative for Unity to map (it maps only
        /// relative "Packages/..." paths, never ones joined to the project root).</summary>
        public static string FullPath(string assetPath)
        {
            if (string.IsNullOrEmpty(assetPath)) return assetPath;
            if (Path.IsPathRooted(assetPath)) return Path.GetFullPath(assetPath);
            string mapped = MapPackagePath(assetPath, PackageFolder);
            return Path.GetFullPath(mapped ?? assetPath);
        }

        static string PackageFolder(string packageName)
        {
            var info = UnityEditor.PackageManager.PackageInfo.FindForAssetPath("Packages/" + packageName);
            return info != null ? info.resolvedPath : null;
        }

        /// <summary>"Packages/NAME/REST" as packageFolder(NAME)/REST, or null (not a package path,
        /// or an unknown package). Pure, for the tests.</summary>
        public static string MapPackagePath(string assetPath, Func<string, string> packageFolder)
        {
            string p = assetPath.Replace('\\', '/');
            if (!p.StartsWith("Packages/", StringComparison.Ordinal)) return null;
            int slash = p.IndexOf('/', "Packages/".Length);
            string name = slash < 0 ? p.Substring("Packages/".Length) : p.Substring("Packages/".Length, slash - "Packages/".Length);
            if (name.Length == 0) return null;
            string root = packageFolder(name);
            if (string.IsNullOrEmpty(root)) return null;
            string rest = slash < 0 ? "" : p.Substring(slash + 1);
            return rest.Length == 0 ? root : Path.Combine(root, rest);
        }

        /// <summary>The model folder the editor tools use (StreamingAssets/BYOC, the package's
        /// Models~, else null: the library's own search, BYOC_HOME first).</summary>
        public static string ModelsFolder()
        {
            return ByocModels.Resolve(null);
        }

        /// <summary>The face library the adapter training wizard adds (`byoc faces`), or null: beside
        /// the model folder in use, in the package's Models~ (the tarball of make unity-package),
        /// in Library/BYOC/faces (Set Up Native Library from Source), then beside BYOC_HOME.</summary>
        public static string FaceLibraryFolder()
        {
            string models = ModelsFolder();
            string package = ByocModels.PackageModelsFolder();
            string home = Environment.GetEnvironmentVariable("BYOC_HOME");
            return FirstFaceLibrary(new[]
            {
                string.IsNullOrEmpty(models) ? null : Path.Combine(models, "faces"),
                package == null ? null : Path.Combine(package, "faces"),
                Path.Combine(Path.Combine(ProjectRoot, "Library"), Path.Combine("BYOC", "faces")),
                string.IsNullOrEmpty(home) ? null : Path.Combine(home, "faces"),
            });
        }

        /// <summary>The first folder that holds at least one library entry (a folder with a
        /// manifest.json), or null. Pure System.IO, for the tests.</summary>
        public static string FirstFaceLibrary(string[] candidates)
        {
            foreach (string dir in candidates)
            {
                if (string.IsNullOrEmpty(dir) || !Directory.Exists(dir)) continue;
                foreach (string entry in Directory.GetDirectories(dir))
                    if (File.Exists(Path.Combine(entry, "manifest.json"))) return dir;
            }
            return null;
        }

        /// <summary>The .byoc file behind an adapter asset.</summary>
        public static string AdapterFile(ByocAdapterAsset adapter)
        {
            string p = AssetDatabase.GetAssetPath(adapter);
            return string.IsNullOrEmpty(p) ? null : FullPath(p);
        }

        /// <summary>Where the toolkit logs this user's adjustments to an adapter (per user, not in
        /// Assets: UserSettings/BYOC/NAME.feedback.jsonl); the wizard fine-tunes from it.</summary>
        public static string FeedbackLogPath(ByocAdapterAsset adapter)
        {
            string name = adapter != null ? adapter.name : "adapter";
            string dir = Path.Combine(Path.Combine(ProjectRoot, "UserSettings"), "BYOC");
            Directory.CreateDirectory(dir);
            return Path.Combine(dir, name + ".feedback.jsonl");
        }

        /// <summary>Where the wizard keeps an adapter's training dataset (outside Assets/, so Unity
        /// does not import it): fine-tuning rehearses on it so the adapter does not forget.</summary>
        public static string DatasetPath(ByocAdapterAsset adapter)
        {
            string name = adapter != null ? adapter.name : "adapter";
            string dir = Path.Combine(Path.Combine(ProjectRoot, "UserSettings"), "BYOC");
            Directory.CreateDirectory(dir);
            return Path.Combine(dir, name + ".dataset");
        }

        /// <summary>A path inside the project, or inside this package wherever it is installed,
        /// as an asset path ("Assets/...", "Packages/com.byoc.facial-animation/..."), or null.</summary>
        public static string ToAssetPath(string fullPath)
        {
            string p = Path.GetFullPath(fullPath).Replace('\\', '/');
            string pkg = ByocPlugins.PackageRoot();
            if (pkg != null)
            {
                string pr = Path.GetFullPath(pkg).Replace('\\', '/').TrimEnd('/') + "/";
                if (p.StartsWith(pr, StringComparison.Ordinal)) return "Packages/" + ByocModels.PackageName + "/" + p.Substring(pr.Length);
            }
            string root = ProjectRoot.Replace('\\', '/').TrimEnd('/') + "/";
            return p.StartsWith(root, StringComparison.Ordinal) ? p.Substring(root.Length) : null;
        }

        [MenuItem("Window/BYOC/Copy Models to StreamingAssets")]
        public static void CopyModelsToStreamingAssets()
        {
            string src = ByocModels.PackageModelsFolder();
            if (src == null)
            {
                EditorUtility.DisplayDialog("BYOC", "The package has no Models~ folder (a git install). Install the tarball of make unity-package, run Window > BYOC > Set Up Native Library from Source (Linux), or copy a provisioned model folder (models/, face_indices.json, manifest.json) to Assets/StreamingAssets/BYOC yourself.", "OK");
                return;
            }
            string dst = Path.Combine(Application.streamingAssetsPath, ByocModels.FolderName);
            CopyModels(src, dst);
            AssetDatabase.Refresh();
            Debug.Log("BYOC: models copied to " + dst);
        }

        /// <summary>Copies a model folder; manifest.json goes last, so a folder with the new
        /// manifest is complete (ByocModels.SameModels compares manifests).</summary>
        public static void CopyModels(string src, string dst)
        {
            foreach (string f in ByocModels.Files)
            {
                string from = Path.Combine(src, f);
                if (!File.Exists(from)) throw new FileNotFoundException("BYOC model file missing: " + from, from);
            }
            string manifest = Path.Combine(dst, "manifest.json");
            if (File.Exists(manifest)) File.Delete(manifest);
            foreach (string f in ByocModels.Files)
            {
                if (f == "manifest.json") continue;
                CopyFileAtomically(Path.Combine(src, f), Path.Combine(dst, f));
            }
            CopyFileAtomically(Path.Combine(src, "manifest.json"), manifest);
        }

        static void CopyFileAtomically(string from, string to)
        {
            Directory.CreateDirectory(Path.GetDirectoryName(to));
            string tmp = to + ".tmp";
            File.Copy(from, tmp, true);
            if (File.Exists(to)) File.Delete(to);
            File.Move(tmp, to);
        }
    }

    /// <summary>Players load the base model from StreamingAssets/BYOC: copies it there before a
    /// build when the package carries it and the project has none, or an older one (the
    /// manifests differ: the package was upgraded).</summary>
    sealed class ByocBuildPreprocessor : IPreprocessBuildWithReport
    {
        public int callbackOrder { get { return 0; } }

        public void OnPreprocessBuild(BuildReport report)
        {
            string dst = Path.Combine(Application.streamingAssetsPath, ByocModels.FolderName);
            string src = ByocModels.PackageModelsFolder();
            if (src == null)
            {
                if (!ByocModels.IsModelFolder(dst))
                    Debug.LogWarning("BYOC: no base model in Assets/StreamingAssets/BYOC and none in the package: FaceAnimator will not start in this player unless you set its models folder.");
                return;
            }
            if (ByocModels.SameModels(src, dst)) return;
            bool upgrade = ByocModels.IsModelFolder(dst);
            ByocEditorUtil.CopyModels(src, dst);
            AssetDatabase.Refresh();
            Debug.Log("BYOC: " + (upgrade ? "replaced the base model in " + dst + " with the package's (its manifest differs)" : "copied the base model to " + dst) + " for the build.");
        }
    }
}
