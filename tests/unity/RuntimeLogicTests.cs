// Tests of the package's Unity-independent logic, run with Mono by tools/unity_check.sh against
// the Runtime and Editor assemblies compiled on tests/unity/UnityStandIn. Only code that touches
// no Unity member at run time is called (the stand-in's members throw); what it checks:
// ONNX Runtime's location per platform (ByocPlugins), the Input System key names (ByocInput),
// the model file list and manifest comparison (ByocModels), the Packages/ path mapping
// (ByocEditorUtil), the git package id parsing (ByocNativeSetup), and -- against the real
// libbyoc -- FaceAnimator's background opening job handing over or freeing its handles.
//
//   mono RuntimeLogicTests.exe --home BYOC_HOME --tmp DIR --adapter A.byoc
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Reflection;
using Byoc;
using System.Threading;
using Byoc.EditorTools;
using Byoc.Interop;
using UnityEngine;

namespace Byoc.Tests
{
    [AttributeUsage(AttributeTargets.Method)]
    sealed class TestAttribute : Attribute { }

    static class Program
    {
        static string Home, Tmp, AdapterPath;
        static int s_failures;

        static void Check(bool ok, string what)
        {
            if (!ok) throw new Exception(what);
        }

        static void Equal(object expected, object actual, string what)
        {
            if (!Equals(expected, actual)) throw new Exception(what + ": expected " + (expected ?? "null") + ", got " + (actual ?? "null"));
        }

        static int Main(string[] args)
        {
            for (int i = 0; i + 1 < args.Length; i += 2)
            {
                if (args[i] == "--home") Home = args[i + 1];
                else if (args[i] == "--tmp") Tmp = args[i + 1];
                else if (args[i] == "--adapter") AdapterPath = args[i + 1];
            }
            if (Home == null || Tmp == null || AdapterPath == null) { Console.Error.WriteLine("usage: RuntimeLogicTests.exe --home BYOC_HOME --tmp DIR --adapter A.byoc"); return 2; }
            int passed = 0;
            foreach (var m in typeof(Program).GetMethods(BindingFlags.Static | BindingFlags.NonPublic).Where(x => x.GetCustomAttributes(typeof(TestAttribute), false).Length > 0).OrderBy(x => x.MetadataToken))
            {
                try { m.Invoke(null, null); Console.WriteLine("PASS " + m.Name); passed++; }
                catch (TargetInvocationException e) { Console.WriteLine("FAIL " + m.Name + ": " + e.InnerException.Message); s_failures++; }
            }
            Console.WriteLine("runtime logic tests: " + passed + " passed, " + s_failures + " failed");
            return s_failures == 0 && passed > 0 ? 0 : 1;
        }

        [Test]
        static void OnnxRuntimeIsLookedForWhereEachPlatformPutsPlugins()
        {
            var c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.WindowsEditor, "C:/P/Assets", "C:/P/Library/PackageCache/com.byoc.facial-animation@1");
            Equal("C:/P/Library/PackageCache/com.byoc.facial-animation@1/Plugins/Windows/x86_64/onnxruntime.dll", c[0], "Windows Editor: the package's plugin first");
            Equal("C:/P/Assets/Plugins/BYOC/Windows/x86_64/onnxruntime.dll", c[1], "Windows Editor: then the project's");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.WindowsPlayer, "D:/Game/Game_Data", null);
            Equal("D:/Game/Game_Data/Plugins/x86_64/onnxruntime.dll", c[0], "Windows player");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.LinuxEditor, "/p/Assets", "/p/Packages/com.byoc.facial-animation");
            Equal("/p/Packages/com.byoc.facial-animation/Plugins/Linux/x86_64/libonnxruntime.so", c[0], "Linux Editor");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.LinuxPlayer, "/g/G_Data", null);
            Equal("/g/G_Data/Plugins/x86_64/libonnxruntime.so", c[0], "Linux player");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.OSXPlayer, "/Applications/G.app/Contents", null);
            Equal("/Applications/G.app/Contents/PlugIns/libonnxruntime.dylib", c[0], "macOS player");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.OSXEditor, "/u/p/Assets", "/u/pkg");
            Equal("/u/pkg/Plugins/macOS/libonnxruntime.dylib", c[0], "macOS Editor");
            c = ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.IPhonePlayer, "/var/app/G.app/Data", null);
            Equal("/var/app/G.app/Frameworks/onnxruntime.framework/onnxruntime", c[0], "iOS: the embedded framework");
            Equal(0, ByocPlugins.OnnxRuntimeCandidates(RuntimePlatform.Android, "/data/app/base.apk", null).Count, "Android: by name, in the library");
        }

        [Test]
        static void KeyCodesMapToInputSystemKeyNames()
        {
            Equal("N", ByocInput.InputSystemKeyName(KeyCode.N), "letters");
            Equal("Digit1", ByocInput.InputSystemKeyName(KeyCode.Alpha1), "digits");
            Equal("Enter", ByocInput.InputSystemKeyName(KeyCode.Return), "Return");
            Equal("LeftCtrl", ByocInput.InputSystemKeyName(KeyCode.LeftControl), "Control");
            Equal("Numpad5", ByocInput.InputSystemKeyName(KeyCode.Keypad5), "keypad digits");
            Equal("NumpadEnter", ByocInput.InputSystemKeyName(KeyCode.KeypadEnter), "keypad enter");
            Equal("Backquote", ByocInput.InputSystemKeyName(KeyCode.BackQuote), "back quote");
            Equal(null, ByocInput.InputSystemKeyName(KeyCode.Mouse0), "mouse buttons are no keys");
            Equal(null, ByocInput.InputSystemKeyName(KeyCode.JoystickButton0), "joystick buttons are no keys");
            Equal(false, ByocInput.GetKeyDown(KeyCode.None), "None is never down");
        }

        [Test]
        static void ModelFilesAreTheProvisionedOnes()
        {
            var provisioned = new HashSet<string>(Directory.GetFiles(Path.Combine(Home, "models"), "*.onnx").Select(f => "models/" + Path.GetFileName(f)));
            provisioned.Add("manifest.json");
            provisioned.Add("face_indices.json");
            var listed = new HashSet<string>(ByocModels.Files);
            Check(listed.SetEquals(provisioned), "ByocModels.Files (copied to StreamingAssets and out of Android APKs) is {" + string.Join(", ", listed.OrderBy(x => x)) +
                "}, the provisioned model folder has {" + string.Join(", ", provisioned.OrderBy(x => x)) + "}");
        }

        [Test]
        static void ModelsAreCopiedAgainWhenTheManifestChanges()
        {
            string a = Path.Combine(Tmp, "models_a"), b = Path.Combine(Tmp, "models_b");
            foreach (string d in new[] { a, b })
                foreach (string f in ByocModels.Files)
                {
                    string p = Path.Combine(d, f);
                    Directory.CreateDirectory(Path.GetDirectoryName(p));
                    File.WriteAllText(p, f == "manifest.json" ? "{\"stamp\": 1}" : "model");
                }
            Check(ByocModels.SameModels(a, b), "same manifest and files: nothing to copy");
            File.WriteAllText(Path.Combine(b, "manifest.json"), "{\"stamp\": 2}");
            Check(!ByocModels.SameModels(a, b), "another manifest (an upgrade): copy again");
            File.WriteAllText(Path.Combine(b, "manifest.json"), "{\"stamp\": 1}");
            File.Delete(Path.Combine(b, "models/face_blendshapes.onnx"));
            Check(!ByocModels.SameModels(a, b), "a model file missing: copy again");
            Check(!ByocModels.SameModels(a, Path.Combine(Tmp, "nothing")), "no folder: copy");
        }

        [Test]
        static void PackagePathsMapThroughThePackageManager()
        {
            Func<string, string> roots = n => n == "com.byoc.facial-animation" ? "/p/Library/PackageCache/com.byoc.facial-animation@abc" : null;
            Equal("/p/Library/PackageCache/com.byoc.facial-animation@abc/Samples~/x.byoc".Replace('/', Path.DirectorySeparatorChar),
                ByocEditorUtil.MapPackagePath("Packages/com.byoc.facial-animation/Samples~/x.byoc", roots).Replace('/', Path.DirectorySeparatorChar), "a package asset");
            Equal("/p/Library/PackageCache/com.byoc.facial-animation@abc", ByocEditorUtil.MapPackagePath("Packages/com.byoc.facial-animation", roots), "the package folder");
            Equal(null, ByocEditorUtil.MapPackagePath("Assets/x.byoc", roots), "project assets are not package paths");
            Equal(null, ByocEditorUtil.MapPackagePath("Packages/com.other/x", roots), "an unknown package is left to Unity");
        }

        [Test]
        static void TheFaceLibraryIsTheFirstFolderWithAnEntry()
        {
            string root = Path.Combine(Path.GetTempPath(), "byoc-faces-" + Guid.NewGuid().ToString("N"));
            string empty = Path.Combine(root, "empty"), strays = Path.Combine(root, "strays"), library = Path.Combine(root, "library"), later = Path.Combine(root, "later");
            Directory.CreateDirectory(empty);
            Directory.CreateDirectory(Path.Combine(strays, "not_an_entry"));
            foreach (string d in new[] { library, later })
            {
                Directory.CreateDirectory(Path.Combine(d, "face_a"));
                File.WriteAllText(Path.Combine(Path.Combine(d, "face_a"), "manifest.json"), "{}");
            }
            try
            {
                Equal(library, ByocEditorUtil.FirstFaceLibrary(new[] { null, Path.Combine(root, "missing"), empty, strays, library, later }), "the first folder holding an entry");
                Equal(null, ByocEditorUtil.FirstFaceLibrary(new[] { empty, strays, null }), "no entry anywhere");
            }
            finally
            {
                Directory.Delete(root, true);
            }
        }

        [Test]
        static void ARangeIsKeptPerUserAndTopology()
        {
            string[] arkit = { "jawOpen", "eyeBlinkLeft" }, other = { "A", "I" };
            string a = RangeStore.PathFor("/data/BYOC", "me", arkit);
            Equal(a, RangeStore.PathFor("/data/BYOC", "me", (string[])arkit.Clone()), "the same names give the same file");
            Check(a != RangeStore.PathFor("/data/BYOC", "me", other), "other names, another file");
            Check(a != RangeStore.PathFor("/data/BYOC", "you", arkit), "another user, another file");
            Equal(RangeStore.PathFor("/data/BYOC", null, arkit), RangeStore.PathFor("/data/BYOC", "default", arkit), "no user id is the default user");
            Equal("811c9dc5", RangeStore.TopologyHash(new string[0]), "FNV-1a of nothing");
            Equal("e40c292c", RangeStore.TopologyHash(new[] { "a" }), "FNV-1a of \"a\"");
        }

        [Test]
        static void ANeutralSavedBeforeTheLayoutVersionLoadsAndAnotherLayoutDoesNot()
        {
            string dir = Path.Combine(Path.GetTempPath(), "byoc-neutral-" + Guid.NewGuid().ToString("N"));
            Directory.CreateDirectory(dir);
            try
            {
                var v = new float[ByocNative.NeutralLength];
                for (int i = 0; i < v.Length; i++) v[i] = i * 0.001f;
                string now = Path.Combine(dir, "now.bin");
                NeutralStore.Save(now, v);
                Check(NeutralStore.Load(now).SequenceEqual(v), "a neutral saved now loads");
                // what package versions up to ABI 6 wrote: "BYOCNTR2", the ABI version, the values
                Func<string, uint, string> legacy = (magic, version) =>
                {
                    string p = Path.Combine(dir, magic + version + ".bin");
                    using (var w = new BinaryWriter(File.Create(p)))
                    {
                        w.Write(System.Text.Encoding.ASCII.GetBytes(magic));
                        w.Write(version);
                        w.Write(v.Length);
                        foreach (float x in v) w.Write(x);
                    }
                    return p;
                };
                Check(NeutralStore.Load(legacy("BYOCNTR2", 6)).SequenceEqual(v), "an ABI 6 neutral (layout 4) is kept across the update");
                Equal(null, NeutralStore.Load(legacy("BYOCNTR2", 5)), "an older ABI's neutral");
                Equal(null, NeutralStore.Load(legacy("BYOCNTR3", ByocNative.BYOC_FEATURE_VERSION + 1)), "another feature layout");
                File.WriteAllBytes(Path.Combine(dir, "short.bin"), new byte[] { (byte)'B', (byte)'Y' });
                Equal(null, NeutralStore.Load(Path.Combine(dir, "short.bin")), "a truncated file");
            }
            finally
            {
                Directory.Delete(dir, true);
            }
        }

        [Test]
        static void GitPackageIdsGiveTheUrlAndRevision()
        {
            string url, rev;
            Check(ByocNativeSetup.ParseGitPackageId("com.byoc.facial-animation@https://example.org/org/byoc.git?path=unity#v0.1.0", out url, out rev), "https with path and revision");
            Equal("https://example.org/org/byoc.git", url, "url");
            Equal("v0.1.0", rev, "revision");
            Check(ByocNativeSetup.ParseGitPackageId("com.byoc.facial-animation@git@example.org:org/byoc.git?path=unity", out url, out rev), "ssh");
            Equal("git@example.org:org/byoc.git", url, "ssh url");
            Equal("", rev, "no revision");
            Check(ByocNativeSetup.ParseGitPackageId("com.byoc.facial-animation@git+file:///srv/byoc.git#main", out url, out rev), "git+file");
            Equal("file:///srv/byoc.git", url, "file url");
            Check(!ByocNativeSetup.ParseGitPackageId("com.byoc.facial-animation", out url, out rev), "no @: not a git id");
        }

        // ---- FaceAnimator.OpenJob (private: reached by reflection) ----------------------------

        static readonly Type JobType = typeof(FaceAnimator).GetNestedType("OpenJob", BindingFlags.NonPublic);

        static object NewJob(string adapter, string models)
        {
            object job = Activator.CreateInstance(JobType, true);
            Set(job, "AdapterFile", adapter);
            Set(job, "ModelsDir", models);
            Set(job, "Options", Tracker.DefaultOptions());
            Set(job, "NeutralPath", Path.Combine(Tmp, "no_neutral.bin"));
            Set(job, "PersistNeutral", false);
            return job;
        }

        static void Set(object o, string field, object value) { JobType.GetField(field).SetValue(o, value); }
        static T Get<T>(object o, string field) { return (T)JobType.GetField(field).GetValue(o); }
        static void Call(object o, string method) { JobType.GetMethod(method).Invoke(o, null); }

        [Test]
        static void OpeningInTheBackgroundHandsOverOrFreesTheHandles()
        {
            Check(JobType != null, "FaceAnimator has its OpenJob");
            // opened on another thread, the handles work on this one
            object job = NewJob(AdapterPath, Home);
            var t = new Thread(() => Call(job, "Run"));
            t.Start();
            t.Join();
            Check((bool)JobType.GetProperty("Done").GetValue(job), "done after Run");
            Check(Get<Exception>(job, "Error") == null, "no error: " + Get<Exception>(job, "Error"));
            Tracker tracker = Get<Tracker>(job, "Tracker");
            Adapter adapter = Get<Adapter>(job, "Adapter");
            Check(tracker != null && !tracker.IsDisposed && adapter != null, "the tracker and the adapter are handed over");
            Equal(adapter.Names.Length, tracker.OutputCount, "the tracker has the adapter loaded");
            // the component went away after the job finished: Abandon frees what it made
            Call(job, "Abandon");
            Check(tracker.IsDisposed, "Abandon after Run frees the tracker");
            Check(Get<Tracker>(job, "Tracker") == null, "and forgets it");

            // the component went away while the job ran: the job frees them itself
            job = NewJob(AdapterPath, Home);
            Call(job, "Abandon");
            Call(job, "Run");
            Check(Get<Tracker>(job, "Tracker") == null && Get<Adapter>(job, "Adapter") == null, "an abandoned job hands nothing over");

            // a failure leaves no handles and keeps the error for the main thread
            job = NewJob(AdapterPath, Path.Combine(Tmp, "no_models_here"));
            Call(job, "Run");
            Check(Get<Exception>(job, "Error") is ByocException, "a missing model folder is a ByocException (" + Get<Exception>(job, "Error") + ")");
            Check(Get<Tracker>(job, "Tracker") == null && Get<Adapter>(job, "Adapter") == null, "the adapter loaded before the failure is freed");
        }
    }
}
