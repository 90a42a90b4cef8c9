// Tests of the Unity package's interop layer (unity/Runtime/Interop) against the real
// libbyoc, run with Mono by tools/unity_check.sh. A small self-contained runner: every
// method marked [Test] runs once; PASS / FAIL / SKIP per test; exit code 1 on any failure.
//
//   mono InteropTests.exe --home BYOC_HOME --adapter A.byoc --photo obama.rgb
//                         [--header include/byoc.h] [--character C.glb] [--tmp DIR]
//                         [--only TEST1,TEST2] [--debug-exports yes|no]
//
// --debug-exports says which library this is: "no" for the release build the package ships
// (PanicBoundary then checks that byoc_debug_panic is NOT exported: an iOS/IL2CPP build links
// every declared entry point), "yes" for crates/byoc-test-exports (the same library plus
// that one test export), where PanicBoundary calls it. byoc_debug_panic is declared here, in DebugNative, never in the
// package's ByocNative.
//
// The photo is raw: uint32 LE width, height, stride, then RGB8 rows (top row first).
using System;
using System.Collections.Generic;
using System.IO;
using System.Linq;
using System.Reflection;
using System.Runtime.InteropServices;
using System.Text.RegularExpressions;
using System.Threading;
using Byoc.Interop;

namespace Byoc.Tests
{
    [AttributeUsage(AttributeTargets.Method)]
    sealed class TestAttribute : Attribute { }

    sealed class SkipException : Exception { public SkipException(string m) : base(m) { } }

    sealed class AssertionException : Exception { public AssertionException(string m) : base(m) { } }

    static class Assert
    {
        public static void True(bool c, string what) { if (!c) throw new AssertionException(what); }
        public static void Equal<T>(T expected, T actual, string what)
        {
            if (!EqualityComparer<T>.Default.Equals(expected, actual))
                throw new AssertionException(what + ": expected " + expected + ", got " + actual);
        }
        public static void Near(double expected, double actual, double tol, string what)
        {
            if (!(Math.Abs(expected - actual) <= tol))
                throw new AssertionException(what + ": expected " + expected + " +- " + tol + ", got " + actual);
        }
        public static T Throws<T>(Action a, string what) where T : Exception
        {
            try { a(); }
            catch (T e) { return e; }
            catch (Exception e) { throw new AssertionException(what + ": expected " + typeof(T).Name + ", got " + e.GetType().Name + ": " + e.Message); }
            throw new AssertionException(what + ": expected " + typeof(T).Name + ", nothing was thrown");
        }
        public static ByocException Status(ByocStatus status, Action a, string what)
        {
            var e = Throws<ByocException>(a, what);
            Equal(status, e.Status, what + " (status; message: " + e.NativeMessage + ")");
            True(!string.IsNullOrEmpty(e.NativeMessage), what + ": the exception carries the native message");
            return e;
        }
    }

    sealed class Photo
    {
        public int Width, Height, Stride;
        public byte[] Rgb;

        public static Photo Load(string path)
        {
            byte[] all = File.ReadAllBytes(path);
            if (all.Length < 12) throw new InvalidDataException(path + ": shorter than its 12-byte header");
            var p = new Photo
            {
                Width = (int)BitConverter.ToUInt32(all, 0),
                Height = (int)BitConverter.ToUInt32(all, 4),
                Stride = (int)BitConverter.ToUInt32(all, 8),
            };
            long need = (long)p.Stride * p.Height;
            if (p.Width <= 0 || p.Height <= 0 || p.Stride < p.Width * 3 || all.Length - 12 < need)
                throw new InvalidDataException(path + ": header " + p.Width + "x" + p.Height + " stride " + p.Stride + " does not fit " + (all.Length - 12) + " bytes of pixels");
            p.Rgb = new byte[need];
            Buffer.BlockCopy(all, 12, p.Rgb, 0, (int)need);
            return p;
        }

        /// <summary>Unity's layout: Color32-like RGBA, bottom row first.</summary>
        public Rgba32[] ToRgbaBottomUp()
        {
            var o = new Rgba32[Width * Height];
            for (int y = 0; y < Height; y++)
            {
                int src = (Height - 1 - y) * Stride;
                for (int x = 0; x < Width; x++)
                {
                    int s = src + x * 3;
                    o[y * Width + x] = new Rgba32 { R = Rgb[s], G = Rgb[s + 1], B = Rgb[s + 2], A = 255 };
                }
            }
            return o;
        }
    }

    /// <summary>Stands for UnityEngine.Color32 (4 bytes, r g b a).</summary>
    [StructLayout(LayoutKind.Sequential)]
    struct Rgba32 { public byte R, G, B, A; }

    /// <summary>Test-only exports (crates/byoc-test-exports), not in the shipped ByocNative.</summary>
    static class DebugNative
    {
        [DllImport(ByocNative.Lib, CallingConvention = CallingConvention.Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_debug_panic();
    }

    static class Program
    {
        static string Home, AdapterPath, PhotoPath, HeaderPath, CharacterPath, Tmp, Only, DebugExports;
        static Photo s_photo;
        static Photo ThePhoto { get { return s_photo ?? (s_photo = Photo.Load(PhotoPath)); } }

        static int Main(string[] args)
        {
            for (int i = 0; i + 1 < args.Length; i += 2)
            {
                string v = args[i + 1];
                switch (args[i])
                {
                    case "--home": Home = v; break;
                    case "--adapter": AdapterPath = v; break;
                    case "--photo": PhotoPath = v; break;
                    case "--header": HeaderPath = v; break;
                    case "--character": CharacterPath = v; break;
                    case "--tmp": Tmp = v; break;
                    case "--only": Only = v; break;
                    case "--debug-exports": DebugExports = v; break;
                    default: Console.Error.WriteLine("unknown option " + args[i]); return 2;
                }
            }
            if (Home == null || AdapterPath == null || PhotoPath == null)
            {
                Console.Error.WriteLine("usage: InteropTests.exe --home BYOC_HOME --adapter A.byoc --photo P.rgb [--header byoc.h] [--character C.glb] [--tmp DIR]");
                return 2;
            }
            if (Tmp == null) Tmp = Path.Combine(Path.GetTempPath(), "byoc_interop_tests_" + Environment.TickCount);
            Directory.CreateDirectory(Tmp);

            var tests = typeof(Program).GetMethods(BindingFlags.Static | BindingFlags.NonPublic | BindingFlags.Public)
                .Where(m => m.GetCustomAttributes(typeof(TestAttribute), false).Length > 0)
                .Where(m => Only == null || Only.Split(',').Contains(m.Name))
                .OrderBy(m => m.MetadataToken).ToList();
            int passed = 0, failed = 0, skipped = 0;
            foreach (var t in tests)
            {
                var sw = System.Diagnostics.Stopwatch.StartNew();
                try
                {
                    t.Invoke(null, null);
                    Console.WriteLine("PASS " + t.Name + " (" + sw.ElapsedMilliseconds + " ms)");
                    passed++;
                }
                catch (TargetInvocationException e)
                {
                    var inner = e.InnerException;
                    if (inner is SkipException)
                    {
                        Console.WriteLine("SKIP " + t.Name + ": " + inner.Message);
                        skipped++;
                    }
                    else
                    {
                        Console.WriteLine("FAIL " + t.Name + ": " + inner.GetType().Name + ": " + inner.Message);
                        if (!(inner is AssertionException)) Console.WriteLine(inner.StackTrace);
                        failed++;
                    }
                }
            }
            GC.Collect();
            GC.WaitForPendingFinalizers();
            if (passed + failed + skipped == 0) { Console.WriteLine("no test matched --only " + Only); return 1; }
            Console.WriteLine("interop tests: " + passed + " passed, " + failed + " failed, " + skipped + " skipped");
            return failed == 0 ? 0 : 1;
        }

        // ---- helpers -------------------------------------------------------------------

        static ByocTrackerOptions StillOptions()
        {
            var o = Tracker.DefaultOptions();
            o.Still = 1;
            return o;
        }

        static Tracker OpenTracker(Adapter adapter, bool still = true)
        {
            var t = still ? Tracker.Open(Home, null, StillOptions()) : Tracker.Open(Home);
            if (adapter != null) t.SetAdapter(adapter);
            return t;
        }

        static ByocFace ProcessPhoto(Tracker t, double time)
        {
            var p = ThePhoto;
            return t.Process(p.Rgb, p.Width, p.Height, p.Stride, PixelFormat.Rgb8, false, time);
        }

        static void AssertCoefficients(float[] c, int n, string what)
        {
            Assert.Equal(n, c.Length, what + ": coefficient count");
            for (int i = 0; i < c.Length; i++)
                Assert.True(c[i] >= 0f && c[i] <= 1f && !float.IsNaN(c[i]), what + ": coefficient " + i + " = " + c[i] + " is in [0, 1]");
        }

        static void AssertUnitQuaternion(ByocFace f, string what)
        {
            double n = Math.Sqrt(f.RotationX * f.RotationX + f.RotationY * f.RotationY + f.RotationZ * f.RotationZ + f.RotationW * f.RotationW);
            Assert.Near(1.0, n, 1e-3, what + ": |rotation|");
        }

        /// <summary>A C struct layout with natural alignment: offsets of the fields and the size.</summary>
        static int[] CLayout(int[] sizes, int[] aligns, out int size)
        {
            var off = new int[sizes.Length];
            int o = 0, maxAlign = 1;
            for (int i = 0; i < sizes.Length; i++)
            {
                o = (o + aligns[i] - 1) / aligns[i] * aligns[i];
                off[i] = o;
                o += sizes[i];
                maxAlign = Math.Max(maxAlign, aligns[i]);
            }
            size = (o + maxAlign - 1) / maxAlign * maxAlign;
            return off;
        }

        /// <summary>Checks Marshal.SizeOf / OffsetOf of a C# struct against the C layout of the
        /// header's fields: (C# field name, C size, C alignment) per field, in order.</summary>
        static void CheckLayout(Type t, params object[] fields)
        {
            int n = fields.Length / 3;
            var names = new string[n];
            var sizes = new int[n];
            var aligns = new int[n];
            for (int i = 0; i < n; i++)
            {
                names[i] = (string)fields[3 * i];
                sizes[i] = (int)fields[3 * i + 1];
                aligns[i] = (int)fields[3 * i + 2];
            }
            int size;
            var off = CLayout(sizes, aligns, out size);
            Assert.Equal(size, Marshal.SizeOf(t), t.Name + " size");
            for (int i = 0; i < n; i++)
                Assert.Equal(off[i], (int)Marshal.OffsetOf(t, names[i]), t.Name + "." + names[i] + " offset");
            // every C# field is accounted for
            Assert.Equal(n, t.GetFields(BindingFlags.Instance | BindingFlags.Public | BindingFlags.NonPublic).Length, t.Name + " field count");
        }

        // ---- tests ---------------------------------------------------------------------

        [Test]
        static void AbiVersionMatches()
        {
            ByocLibrary.EnsureCompatible();
            Assert.Equal(ByocNative.BYOC_ABI_VERSION, ByocLibrary.NativeAbiVersion, "byoc_abi_version()");
            ByocLibrary.EnsureCompatible(); // cached, no second check needed but harmless
        }

        [Test]
        static void HeaderConstantsMatch()
        {
            if (HeaderPath == null || !File.Exists(HeaderPath)) throw new SkipException("no --header");
            string h = File.ReadAllText(HeaderPath);
            // integer defines are uint constants; a define like 1e6 is a float one
            foreach (Match m in Regex.Matches(h, @"#define (BYOC_[A-Z0-9_]+) ([0-9][0-9.eE+]*)\s*$", RegexOptions.Multiline))
            {
                var f = typeof(ByocNative).GetField(m.Groups[1].Value);
                Assert.True(f != null, "ByocNative declares " + m.Groups[1].Value);
                object v = f.GetValue(null);
                if (v is float || v is double)
                    Assert.Near(double.Parse(m.Groups[2].Value, System.Globalization.CultureInfo.InvariantCulture), Convert.ToDouble(v), 1e-6 * Math.Abs(Convert.ToDouble(v)), m.Groups[1].Value);
                else
                    Assert.Equal(uint.Parse(m.Groups[2].Value), (uint)v, m.Groups[1].Value);
            }
            foreach (Match m in Regex.Matches(h, @"\bBYOC_(OK|ERR_[A-Z_]+) = (\d+)"))
            {
                string cname = m.Groups[1].Value == "OK" ? "BYOC_OK" : "BYOC_" + m.Groups[1].Value;
                var s = (ByocStatus)uint.Parse(m.Groups[2].Value);
                Assert.Equal(cname, ByocException.StatusName(s), "status " + m.Groups[2].Value);
            }
        }

        [Test]
        static void EveryExportIsDeclared()
        {
            if (HeaderPath == null || !File.Exists(HeaderPath)) throw new SkipException("no --header");
            string h = File.ReadAllText(HeaderPath);
            var exports = Regex.Matches(h, @"^(?:byoc_status|void|uint32_t|size_t)\s+(byoc_\w+)\(", RegexOptions.Multiline)
                .Cast<Match>().Select(m => m.Groups[1].Value).ToList();
            // the test export lives in crates/byoc-test-exports, not in the library's header
            var testOnly = typeof(DebugNative).GetMethods(BindingFlags.Static | BindingFlags.Public).Select(m => m.Name).ToList();
            var leaked = testOnly.Where(e => exports.Contains(e)).ToList();
            Assert.True(leaked.Count == 0, "test-only exports in the library's header: " + string.Join(", ", leaked));
            Assert.True(exports.Count > 60, "found the header's exports (" + exports.Count + ")");
            var declared = typeof(ByocNative).GetMethods(BindingFlags.Static | BindingFlags.Public)
                .Where(m => (m.Attributes & MethodAttributes.PinvokeImpl) != 0).Select(m => m.Name).ToList();
            var missing = exports.Where(e => !declared.Contains(e)).ToList();
            Assert.True(missing.Count == 0, "exports without a DllImport: " + string.Join(", ", missing));
            var extra = declared.Where(d => !exports.Contains(d)).ToList();
            Assert.True(extra.Count == 0, "DllImports the header does not have: " + string.Join(", ", extra));
            // parameter counts match the header's prototypes
            foreach (Match m in Regex.Matches(h, @"^(?:byoc_status|void|uint32_t|size_t)\s+(byoc_\w+)\(([^;]*)\);", RegexOptions.Multiline))
            {
                string ps = Regex.Replace(m.Groups[2].Value, @"\s+", " ").Trim();
                int count = ps == "void" || ps == "" ? 0 : ps.Split(',').Length;
                var mi = typeof(ByocNative).GetMethod(m.Groups[1].Value) ?? typeof(DebugNative).GetMethod(m.Groups[1].Value);
                Assert.Equal(count, mi.GetParameters().Length, m.Groups[1].Value + " parameter count");
            }
        }

        [Test]
        static void StructLayoutsMatchTheHeader()
        {
            int ptr = IntPtr.Size; // pointers and size_t
            CheckLayout(typeof(ByocAdapterMetrics), "TestMae", 8, 8, "BaselineMae", 8, 8, "ZeroMae", 8, 8, "Ratio", 8, 8,
                "ActiveMae", 8, 8, "FalseActivation", 8, 8, "MeanR", 8, 8, "KeyR", 8, 8, "ValMae", 8, 8, "Epochs", 4, 4, "TestSamples", 4, 4, "Finetunes", 4, 4);
            CheckLayout(typeof(ByocFrame), "Data", ptr, ptr, "DataLen", ptr, ptr, "Width", 4, 4, "Height", 4, 4, "Stride", 4, 4, "Format", 4, 4, "BottomUp", 4, 4);
            CheckLayout(typeof(ByocTrainOptions), "Hidden", 4, 4, "MaxEpochs", 4, 4, "Patience", 4, 4, "LearningRate", 4, 4, "Seed", 8, 8, "MediapipePrior", 4, 4, "PriorInLoss", 4, 4, "Mirror", 4, 4);
            CheckLayout(typeof(ByocTrainProgress), "Epoch", 4, 4, "MaxEpochs", 4, 4, "TrainLoss", 8, 8, "ValMae", 8, 8, "BestValMae", 8, 8, "Done", 4, 4);
            CheckLayout(typeof(ByocFinetuneReport), "FeedbackSamples", 4, 4, "RehearsalSamples", 4, 4, "Epochs", 4, 4, "FinalLoss", 8, 8, "TornTail", 4, 4);
            CheckLayout(typeof(ByocBindingEntry), "MeshIndex", 4, 4, "SourceIndex", 4, 4, "Kind", 4, 4, "Similarity", 4, 4, "Multiplier", 4, 4, "Offset", 4, 4, "Min", 4, 4, "Max", 4, 4);
            CheckLayout(typeof(ByocSmoothing), "Kind", 4, 4, "MinCutoff", 4, 4, "Beta", 4, 4, "DCutoff", 4, 4, "HeadMinCutoff", 4, 4, "HeadBeta", 4, 4, "EmaExpression", 4, 4, "EmaHead", 4, 4);
            int smoothing = Marshal.SizeOf(typeof(ByocSmoothing));
            Assert.Equal(32, smoothing, "byoc_smoothing is 8 x 4 bytes");
            CheckLayout(typeof(ByocClipOptions), "KeyEvery", 4, 4, "Interpolation", 4, 4, "Smoothing", smoothing, 4);
            CheckLayout(typeof(ByocRamp), "Rise", 8, 8, "Hold", 8, 8, "Fall", 8, 8, "Easing", 4, 4, "Fps", 8, 8);
            // float rotation[4] and float translation[3] are spelled out field by field
            CheckLayout(typeof(ByocFace), "Found", 4, 4, "Score", 4, 4, "Yaw", 4, 4, "Pitch", 4, 4, "Roll", 4, 4,
                "RotationX", 4, 4, "RotationY", 4, 4, "RotationZ", 4, 4, "RotationW", 4, 4,
                "TranslationX", 4, 4, "TranslationY", 4, 4, "TranslationZ", 4, 4, "Scale", 4, 4, "CoefficientCount", 4, 4);
            Assert.Equal(56, Marshal.SizeOf(typeof(ByocFace)), "byoc_face size");
            CheckLayout(typeof(ByocDiagramRow), "Mean", 4, 4, "Key", 4, 4, "Adjusted", 4, 4);
            CheckLayout(typeof(ByocTrackerOptions), "Threads", 4, 4, "Still", 4, 4, "Smoothing", smoothing, 4, "Neutral", 4, 4);
            if (IntPtr.Size == 8)
            {
                Assert.Equal(40, Marshal.SizeOf(typeof(ByocFrame)), "byoc_frame size on 64-bit");
                Assert.Equal(88, Marshal.SizeOf(typeof(ByocAdapterMetrics)), "byoc_adapter_metrics size");
                Assert.Equal(40, Marshal.SizeOf(typeof(ByocRamp)), "byoc_ramp size");
                Assert.Equal(32, Marshal.SizeOf(typeof(ByocFinetuneReport)), "byoc_finetune_report size");
            }
        }

        [Test]
        static void DefaultsAreSane()
        {
            var t = Tracker.DefaultOptions();
            Assert.Equal(1u, t.Threads, "tracker default threads");
            Assert.Equal(0u, t.Still, "tracker default video mode");
            Assert.Equal(SmoothingKind.OneEuro, t.Smoothing.Kind, "tracker default smoothing");
            var c = Clip.DefaultOptions();
            Assert.Equal(5u, c.KeyEvery, "clip default key_every");
            var r = Clip.DefaultRamp();
            Assert.True(r.Fps > 0 && r.Rise > 0, "ramp defaults");
            var o = Trainer.DefaultOptions();
            Assert.Equal(256u, o.Hidden, "train default hidden");
            Assert.Equal(0.5f, o.MediapipePrior, "train default prior");
            Assert.Equal(0u, o.PriorInLoss, "train default: the prior mixed in when predicting");
            Assert.Equal(1u, o.Mirror, "train default: mirror images");
        }

        [Test]
        static void EveryHandleKindCreatesAndFrees()
        {
            var p = ThePhoto;
            var adapter = Adapter.Load(AdapterPath);
            var tracker = Tracker.Open(Home);
            var clip = Clip.Create(adapter);
            var log = FeedbackLog.Open(Path.Combine(Tmp, "handles_feedback.jsonl"), clip);
            var binding = Binding.Create(adapter.Names, new[] { "jawOpen" });
            var dataset = DatasetBuilder.Create("photo", adapter.Names, 20, 7, Home);
            dataset.SetRest(Pin(p.Rgb), p.Rgb.Length, p.Width, p.Height, p.Stride, PixelFormat.Rgb8, false);
            UnpinAll();
            var coefs = new float[adapter.OutputCount];
            for (int i = 0; i < 20; i++)
            {
                dataset.Sample(i, coefs);
                var f = PinnedFrame(p);
                Assert.True(dataset.Add(ref f, coefs), "the photo's face is found in sample " + i);
                UnpinAll();
            }
            var opts = Trainer.DefaultOptions();
            opts.MaxEpochs = 2;
            var trainer = Trainer.Create(dataset, opts);

            var all = new IDisposable[] { trainer, dataset, binding, log, clip, tracker, adapter };
            var handles = new SafeHandle[] { trainer.Handle, dataset.Handle, binding.Handle, log.Handle, clip.Handle, tracker.Handle, adapter.Handle };
            foreach (var h in handles) Assert.True(!h.IsInvalid && !h.IsClosed, h.GetType().Name + " is live");
            foreach (var d in all) { d.Dispose(); d.Dispose(); }
            foreach (var h in handles) Assert.True(h.IsClosed, h.GetType().Name + " is closed");
            // a disposed wrapper refuses further use (the marshaller never passes a freed pointer)
            Assert.Throws<ObjectDisposedException>(() => { var n = adapter.OutputCount; }, "adapter after Dispose");
            Assert.Throws<ObjectDisposedException>(() => clip.AddKey(0), "clip after Dispose");
            Assert.Throws<ObjectDisposedException>(() => tracker.Reset(), "tracker after Dispose");
            Assert.Throws<ObjectDisposedException>(() => trainer.Step(1), "trainer after Dispose");
            // finalizers of never-disposed wrappers free too (no crash at GC)
            for (int i = 0; i < 3; i++) Adapter.Load(AdapterPath);
            GC.Collect();
            GC.WaitForPendingFinalizers();
        }

        static readonly List<GCHandle> s_pins = new List<GCHandle>();
        static IntPtr Pin(object o)
        {
            var h = GCHandle.Alloc(o, GCHandleType.Pinned);
            s_pins.Add(h);
            return h.AddrOfPinnedObject();
        }
        static void UnpinAll() { foreach (var h in s_pins) h.Free(); s_pins.Clear(); }
        static ByocFrame PinnedFrame(Photo p)
        {
            return ByocFrame.Create(Pin(p.Rgb), p.Rgb.Length, p.Width, p.Height, p.Stride, PixelFormat.Rgb8, false);
        }

        [Test]
        static void TrackerWithAdapterFindsTheFace()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                Assert.Equal(52, adapter.OutputCount, "adapter outputs");
                Assert.Equal(52, tracker.OutputCount, "tracker outputs");
                tracker.WantFeatures = true;
                tracker.WantLandmarks = true;
                var face = ProcessPhoto(tracker, 0.0);
                Assert.True(face.HasFace, "a face is found in the photo");
                Assert.True(face.Score > 0.5f, "presence score " + face.Score);
                Assert.Equal(52u, face.CoefficientCount, "coefficient_count");
                AssertCoefficients(tracker.Coefficients, 52, "photo");
                AssertUnitQuaternion(face, "photo");
                Assert.True(face.Scale > 0, "scale");
                Assert.True(face.TranslationX > 0 && face.TranslationX < ThePhoto.Width, "translation x inside the image");
                Assert.True(tracker.Features.Any(v => v != 0f), "features filled");
                Assert.True(tracker.Landmarks.Any(v => v != 0f), "landmarks filled");
                var first = (float[])tracker.Coefficients.Clone();

                // The same picture the way Unity hands it over (Color32[], RGBA, bottom row first).
                var rgba = ThePhoto.ToRgbaBottomUp();
                var face2 = tracker.Process(rgba, ThePhoto.Width, ThePhoto.Height, PixelFormat.Rgba8, true, 1.0);
                Assert.True(face2.HasFace, "a face is found in the RGBA bottom-up copy");
                for (int i = 0; i < 52; i++)
                    Assert.Near(first[i], tracker.Coefficients[i], 0.02, "coefficient " + i + " from RGBA bottom-up vs RGB top-down");
                Assert.Near(face.Yaw, face2.Yaw, 0.5, "yaw from both layouts");

                // Predict from the features gives what the tracker gave (no smoothing in still mode).
                var pose = new[] { face2.Yaw, face2.Pitch, face2.Roll };
                var predicted = adapter.Predict(tracker.Features, pose);
                AssertCoefficients(predicted, 52, "predict");
            }
        }

        [Test]
        static void VideoModeTracksFrames()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter, false))
            {
                for (int i = 0; i < 4; i++)
                {
                    var f = ProcessPhoto(tracker, i / 30.0);
                    Assert.True(f.HasFace, "frame " + i + " has the face");
                    AssertUnitQuaternion(f, "frame " + i);
                }
                // time going backwards is refused
                var e = Assert.Throws<ByocException>(() => ProcessPhoto(tracker, 0.0), "time going backwards");
                Assert.True(e.Status == ByocStatus.InvalidArgument, "backwards time: " + e.Status + " " + e.NativeMessage);
            }
        }

        [Test]
        static void RecordingMakesTheClipOfItsFrames()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = Tracker.Open(Home))
            using (var rec = Recording.Create(adapter, ClipNeutral.Auto))
            {
                var p = ThePhoto;
                for (int i = 0; i < 4; i++)
                {
                    var f = PinnedFrame(p);
                    Assert.True(rec.Push(tracker, ref f, i / 30.0), "frame " + i + " has the face");
                    UnpinAll();
                }
                var back = PinnedFrame(p);
                var e = Assert.Throws<ByocException>(() => rec.Push(tracker, ref back, 0.0), "time going backwards");
                UnpinAll();
                Assert.True(e.Status == ByocStatus.InvalidArgument, "backwards time: " + e.Status + " " + e.NativeMessage);
                Assert.Equal(4, rec.FrameCount, "a refused frame is not recorded");
                Assert.Equal(4, rec.FaceCount, "faces");
                using (var clip = rec.Finish())
                {
                    Assert.Equal(4, clip.FrameCount, "one clip frame per recorded frame");
                    var v = new float[52];
                    clip.FrameValues(0, v, new float[4]);
                    // the same picture four times is its own median: nothing moves
                    Assert.True(v.All(x => Math.Abs(x) < 0.5f), "values of a still face against its own median");
                }
                Assert.Throws<ByocException>(() => rec.FinishPicture(), "a picture clip from four frames");
                // head turns: four frames are too few to fit them, frames past the last do not
                // exist; either fails the clip with what is missing, and clearing them mends it
                rec.SetHeadTurns(0, 4);
                var few = Assert.Throws<ByocException>(() => rec.Finish(), "head turns on four frames");
                Assert.True(few.NativeMessage.Contains("8 are needed"), "head turns on four frames: " + few.NativeMessage);
                rec.SetHeadTurns(2, 10);
                Assert.Throws<ByocException>(() => rec.Finish(), "head turns past the last frame");
                Assert.Throws<ArgumentOutOfRangeException>(() => rec.SetHeadTurns(-1, 3), "a negative frame");
                rec.SetHeadTurns(0, 0);
                using (var clip = rec.Finish())
                    Assert.Equal(4, clip.FrameCount, "without head turns again");
            }
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = Tracker.Open(Home, null, StillOptions()))
            using (var rec = Recording.Create(adapter, ClipNeutral.Generic))
            {
                var f = PinnedFrame(ThePhoto);
                Assert.True(rec.Push(tracker, ref f, 0.0), "the photo has a face");
                UnpinAll();
                using (var clip = rec.FinishPicture())
                    Assert.True(clip.FrameCount > 1, "a picture becomes a ramp of frames");
            }
            Assert.Throws<ArgumentNullException>(() => Recording.Create(null, ClipNeutral.Auto), "no adapter");
        }

        [Test]
        static void NoFaceLeavesBuffersAlone()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                var gray = new byte[64 * 48 * 4];
                for (int i = 0; i < gray.Length; i++) gray[i] = 128;
                for (int i = 0; i < tracker.Coefficients.Length; i++) tracker.Coefficients[i] = -1f;
                var f = tracker.Process(gray, 64, 48, 0, PixelFormat.Bgra8, false, 0);
                Assert.True(!f.HasFace, "no face in a gray picture");
                Assert.True(tracker.Coefficients.All(v => v == -1f), "coefficients untouched without a face");
            }
        }

        [Test]
        static void StatusesBecomeExceptionsWithTheNativeMessage()
        {
            string missing = Path.Combine(Tmp, "no_such_dir", "missing_adapter.byoc");
            var e = Assert.Status(ByocStatus.Io, () => Adapter.Load(missing), "loading a missing adapter");
            Assert.True(e.NativeMessage.Contains("missing_adapter.byoc"), "the message names the path: " + e.NativeMessage);
            Assert.True(e.Message.Contains("byoc_adapter_load") && e.Message.Contains("BYOC_ERR_IO"), "Message names the call and status: " + e.Message);
            Assert.Equal("byoc_adapter_load", e.Function, "Function");

            // a file that is not an adapter
            string junk = Path.Combine(Tmp, "junk.byoc");
            File.WriteAllText(junk, "not an adapter");
            Assert.Status(ByocStatus.Format, () => Adapter.Load(junk), "loading a junk adapter");

            // a models folder without models
            var m = Assert.Status(ByocStatus.Model, () => Tracker.Open(Tmp), "opening models from an empty folder");
            Assert.True(m.NativeMessage.Contains(Tmp), "the message names the folder: " + m.NativeMessage);

            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                var p = ThePhoto;
                var f = ByocFrame.Create(Pin(p.Rgb), p.Rgb.Length, p.Width, p.Height, p.Stride, PixelFormat.Rgb8, false);
                try
                {
                    var small = new float[10];
                    var b = Assert.Status(ByocStatus.BufferTooSmall, () => tracker.Process(ref f, 0, small, null, null), "10 coefficients for 52");
                    Assert.True(b.NativeMessage.Contains("52"), "the message says what is needed: " + b.NativeMessage);
                    Assert.Status(ByocStatus.BufferTooSmall, () => tracker.Process(ref f, 0, new float[52], null, new float[100]), "100 features for FeatureLength");
                    Assert.True(small.All(v => v == 0), "nothing written on failure");
                    // a frame whose data is shorter than its rows
                    var shortFrame = ByocFrame.Create(f.Data, 100, p.Width, p.Height, p.Stride, PixelFormat.Rgb8, false);
                    Assert.Status(ByocStatus.InvalidArgument, () => tracker.Process(ref shortFrame, 0), "a frame with too little data");
                    var badFormat = f;
                    badFormat.Format = (PixelFormat)9;
                    Assert.Status(ByocStatus.InvalidArgument, () => tracker.Process(ref badFormat, 0), "an unknown pixel format");
                }
                finally { UnpinAll(); }

                // names through a too-small buffer: BUFFER_TOO_SMALL plus the needed size
                Assert.Status(ByocStatus.BufferTooSmall, () => NameIntoTwoBytes(adapter), "a name into 2 bytes");
                Assert.Status(ByocStatus.InvalidArgument, () => adapter.GetName(52), "name past the end");
                Assert.Status(ByocStatus.BufferTooSmall, () => adapter.Predict(new float[ByocNative.FeatureLength], null, new float[3]), "predict into 3 values");
                Assert.Status(ByocStatus.InvalidArgument, () => tracker.SetNeutral(new float[5]), "a neutral of 5 values");
            }
            // the last error is per thread: another thread sees none of this thread's
            string other = null;
            var th = new Thread(() => { other = ByocLibrary.LastError(); });
            th.Start();
            th.Join();
            Assert.Equal("", other, "a fresh thread's last error");
        }

        static unsafe void NameIntoTwoBytes(Adapter adapter)
        {
            byte* buf = stackalloc byte[2];
            UIntPtr needed = UIntPtr.Zero;
            var s = ByocNative.byoc_adapter_name(adapter.Handle, UIntPtr.Zero, buf, (UIntPtr)2, &needed);
            Assert.Equal(adapter.GetName(0).Length + 1, (int)(ulong)needed, "needed includes the NUL");
            ByocLibrary.Check(s, "byoc_adapter_name");
        }

        [Test]
        static void AdapterNamesAndMetrics()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            {
                var names = adapter.Names;
                Assert.Equal(52, names.Length, "names");
                Assert.True(names.Contains("jawOpen") && names.Contains("eyeBlinkLeft"), "ARKit names present: " + string.Join(",", names.Take(5)));
                Assert.Equal(names.Length, names.Distinct().Count(), "names are unique");
                var m = adapter.Metrics;
                Assert.True(m.TestMae > 0 && m.TestMae < m.BaselineMae, "test MAE " + m.TestMae + " beats the baseline " + m.BaselineMae);
                Assert.True(m.TestSamples > 0 && m.Epochs > 0, "metrics recorded");
                string copy = Path.Combine(Tmp, "copy.byoc");
                adapter.Save(copy);
                using (var again = Adapter.Load(copy))
                {
                    Assert.Equal(string.Join(",", names), string.Join(",", again.Names), "names survive save/load");
                    Assert.Near(m.TestMae, again.Metrics.TestMae, 0, "metrics survive save/load");
                }
            }
        }

        [Test]
        static void NeutralCalibrationRoundTrips()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                bool calibrated;
                var generic = tracker.GetNeutral(out calibrated);
                Assert.Equal(ByocNative.NeutralLength, generic.Length, "neutral length");
                Assert.True(!calibrated, "generic neutral at first");
                Assert.True(ProcessPhoto(tracker, 0).HasFace, "face");
                tracker.Calibrate();
                var mine = tracker.GetNeutral(out calibrated);
                Assert.True(calibrated, "calibrated after Calibrate");
                Assert.True(mine.Where((v, i) => Math.Abs(v - generic[i]) > 1e-6).Any(), "the calibrated neutral differs from the generic one");
                // calibrated on this very face: the expression is near rest
                ProcessPhoto(tracker, 1);
                var atRest = (float[])tracker.Coefficients.Clone();
                tracker.Reset();
                Assert.True(!tracker.GetNeutral(out calibrated).SequenceEqual(mine) && !calibrated, "reset brings back the generic neutral");
                tracker.SetNeutral(mine);
                ProcessPhoto(tracker, 2);
                for (int i = 0; i < atRest.Length; i++)
                    Assert.Near(atRest[i], tracker.Coefficients[i], 1e-4, "coefficient " + i + " with the restored neutral");
            }
        }

        [Test]
        static void ARangeTakeMapsTheCoefficientsAndRoundTripsThroughItsFile()
        {
            var expressions = Tracker.RangeExpressions();
            Assert.True(expressions.Length >= 10, expressions.Length + " expressions");
            Assert.Equal("jawOpen", expressions[0].Name, "the first expression");
            Assert.True(expressions.All(e => e.Prompt.Length > 5), "every expression has a prompt");
            string path = Path.Combine(Path.GetTempPath(), "byoc-range-" + Guid.NewGuid().ToString("N") + ".json");
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            using (var other = OpenTracker(adapter))
            {
                try
                {
                    Assert.True(!tracker.HasRange && !tracker.IsTakingRange, "no range at first");
                    tracker.BeginRange();
                    Assert.True(tracker.IsTakingRange, "taking");
                    Assert.True(ProcessPhoto(tracker, 0).HasFace, "face");
                    tracker.Calibrate();
                    ProcessPhoto(tracker, 0.5);
                    tracker.CaptureRange(null);
                    // the same picture as the smile: it cannot rise over the rest
                    ProcessPhoto(tracker, 1);
                    tracker.CaptureRange("smile", 1f);
                    var refused = Assert.Status(ByocStatus.InvalidArgument, () => tracker.CaptureRange("yawn"), "an unknown expression");
                    Assert.True(refused.NativeMessage.Contains("unknown expression"), refused.NativeMessage);
                    Assert.Equal(2, tracker.FinishRange(), "both smile blendshapes are unread");
                    Assert.True(tracker.HasRange && !tracker.IsTakingRange, "the range is on");
                    tracker.SaveRange(path);
                    ProcessPhoto(tracker, 2);
                    AssertCoefficients(tracker.Coefficients, 52, "through the range");
                    Assert.True(tracker.Coefficients.All(v => v == 0f), "the face taken as the rest reads 0 everywhere");
                    other.LoadRange(path);
                    Assert.True(other.HasRange, "loaded");
                    ProcessPhoto(other, 0);
                    other.Calibrate();
                    ProcessPhoto(other, 0.5);
                    ProcessPhoto(other, 1);
                    ProcessPhoto(other, 2);
                    for (int i = 0; i < 52; i++) Assert.Near(tracker.Coefficients[i], other.Coefficients[i], 1e-5, "coefficient " + i + " with the loaded range");
                    File.WriteAllText(path, "{\"format\": \"byoc-range\"");
                    Assert.Status(ByocStatus.Format, () => other.LoadRange(path), "a truncated range file");
                    Assert.True(other.HasRange, "a refused file changes nothing");
                    other.LoadRange(null);
                    Assert.True(!other.HasRange, "cleared");
                }
                finally
                {
                    if (File.Exists(path)) File.Delete(path);
                }
            }
        }

        /// <summary>The root-mean-square size of the landmark block (468 x xyz) of a frame's features.</summary>
        static double ShapeSize(float[] features)
        {
            const int shape = 468 * 3;
            return Math.Sqrt(features.Take(shape).Sum(v => (double)v * v) / shape);
        }

        [Test]
        static void AHeadTurnTakeTakesTheRestFaceOutOfTheFeatures()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                tracker.WantFeatures = true;
                Assert.True(ProcessPhoto(tracker, 0).HasFace, "face");
                double before = ShapeSize(tracker.Features);
                Assert.True(!tracker.HasHeadTurns && !tracker.IsTakingHeadTurns, "no calibration at first");
                tracker.BeginHeadTurns();
                for (int i = 1; i <= 3; i++) ProcessPhoto(tracker, i);
                Assert.True(tracker.IsTakingHeadTurns && tracker.HeadTurnFrames == 3, "taking, " + tracker.HeadTurnFrames + " frames");
                var refused = Assert.Status(ByocStatus.InvalidArgument, () => tracker.FinishHeadTurns(), "too few faces");
                Assert.True(refused.NativeMessage.Contains("8 are needed"), refused.NativeMessage);
                Assert.True(tracker.IsTakingHeadTurns && tracker.HeadTurnFrames == 3, "a refused take is kept");
                for (int i = 4; i <= 9; i++) ProcessPhoto(tracker, i);
                var result = tracker.FinishHeadTurns();
                Assert.Equal(9, result.Frames, "faces fitted");
                // one picture, read as a still: the head never turned
                Assert.True(result.YawSpread < 0.01f && result.PitchSpread < 0.01f && result.RollSpread < 0.01f, "spread " + result.YawSpread + " " + result.PitchSpread + " " + result.RollSpread);
                Assert.True(tracker.HasHeadTurns && !tracker.IsTakingHeadTurns, "the calibration is on");
                // the face the take held reads as no expression now (generic neutral or not)
                ProcessPhoto(tracker, 10);
                double after = ShapeSize(tracker.Features);
                Assert.True(before > 0.01 && after < 0.01 * before, "landmark offsets " + before + " before, " + after + " after");
                // saved, it restores the same reading in another tracker; a damaged file changes nothing
                string path = Path.Combine(Path.GetTempPath(), "byoc-head-turns-" + Guid.NewGuid().ToString("N") + ".json");
                try
                {
                    tracker.SaveHeadTurns(path);
                    using (var other = OpenTracker(adapter))
                    {
                        other.WantFeatures = true;
                        other.LoadHeadTurns(path);
                        Assert.True(other.HasHeadTurns, "loaded");
                        ProcessPhoto(other, 0);
                        Assert.Near(after, ShapeSize(other.Features), 1e-6, "restored from the file");
                        File.WriteAllText(path, "{\"format\": \"byoc-head-turns\"");
                        Assert.Status(ByocStatus.Format, () => other.LoadHeadTurns(path), "a truncated file");
                        Assert.True(other.HasHeadTurns, "a refused file changes nothing");
                        other.LoadHeadTurns(null);
                        Assert.True(!other.HasHeadTurns, "null clears");
                    }
                }
                finally
                {
                    if (File.Exists(path)) File.Delete(path);
                }
                tracker.ClearHeadTurns();
                Assert.True(!tracker.HasHeadTurns, "cleared");
                ProcessPhoto(tracker, 11);
                Assert.Near(before, ShapeSize(tracker.Features), 1e-6, "cleared: the features as they were");
            }
        }

        [Test]
        static void ClipSessionRoundTripsThroughJson()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            using (var clip = Clip.Create(adapter))
            {
                tracker.WantFeatures = true;
                for (int i = 0; i < 8; i++)
                {
                    var f = ProcessPhoto(tracker, i / 30.0);
                    Assert.True(f.HasFace, "face in frame " + i);
                    // vary the frames a little so that interpolation has something to do
                    var c = (float[])tracker.Coefficients.Clone();
                    c[0] = Math.Min(1f, c[0] + 0.05f * i);
                    clip.Push(i / 30.0, f, c, tracker.Features);
                }
                clip.PushEmpty(8 / 30.0);
                Assert.Equal(9, clip.FrameCount, "frames");
                Assert.Equal(52, clip.BlendshapeCount, "blendshapes");
                Assert.Near(8 / 30.0, clip.Duration, 1e-9, "duration");
                Assert.Near(30.0, clip.Fps, 0.5, "fps");
                Assert.Near(3 / 30.0, clip.FrameTime(3), 1e-9, "frame time");
                Assert.Equal(adapter.Names[7], clip.GetName(7), "clip names follow the adapter");

                int jaw = clip.BlendshapeIndex("jawOpen");
                Assert.Equal(Array.IndexOf(adapter.Names, "jawOpen"), jaw, "index of jawOpen");
                Assert.Equal(jaw, clip.BlendshapeIndex("JAW_OPEN"), "index by normalised name");
                Assert.Status(ByocStatus.InvalidArgument, () => clip.BlendshapeIndex("noSuchShape"), "an unknown name");

                string logPath = Path.Combine(Tmp, "session_feedback.jsonl");
                if (File.Exists(logPath)) File.Delete(logPath);
                bool logged;
                using (var log = FeedbackLog.Open(logPath, clip))
                {
                    logged = clip.Adjust(2, jaw, 0.9f, log);
                    clip.Adjust(6, jaw, 0.8f, log);

                    var v = clip.FrameValues(2);
                    Assert.Near(0.9, v[jaw], 1e-6, "the adjusted value");
                    var diagram = clip.Diagram();
                    Assert.Equal(9, diagram.Length, "diagram rows");
                    Assert.True(diagram[2].IsAdjusted && diagram[2].IsKey, "frame 2 is adjusted and a key");
                    Assert.True(diagram[0].IsKey, "the first frame is a key");
                    Assert.True(!diagram[1].IsAdjusted, "frame 1 is not adjusted");

                    float b6 = clip.FrameValues(6)[0];
                    Assert.True(clip.Adjust(6, 0, 0.1f, log), "a third adjustment, logged");
                    Assert.Near(0.1, clip.FrameValues(6)[0], 1e-6, "a second adjustment on frame 6");
                    Assert.True(clip.Undo(log), "undo the last adjustment (retracted from the log)");
                    Assert.Near(b6, clip.FrameValues(6)[0], 1e-6, "the last adjustment is undone");
                    Assert.Near(0.8, clip.FrameValues(6)[jaw], 1e-6, "the one before stays");
                }
                Assert.True(logged, "an adjustment with features is logged");
                Assert.True(new FileInfo(logPath).Length > 0, "the feedback log has data");
                // an adjustment without a log, undone without one
                clip.Adjust(5, 1, 0.3f, null);
                Assert.True(clip.Undo(), "undo without a log");

                var pref = clip.Preference();
                Assert.True(Math.Abs(pref[jaw]) > 1e-4, "a preference for jawOpen: " + pref[jaw]);
                var auto0 = new float[52];
                clip.AutoValues(0, auto0);
                clip.ApplyPreference();
                // frame 0 is a key that was not adjusted: it holds auto + preference
                Assert.Near(Math.Min(1.0, Math.Max(0.0, auto0[jaw] + pref[jaw])), clip.FrameValues(0)[jaw], 1e-5, "preference applied to frame 0");
                Assert.Near(0.9, clip.FrameValues(2)[jaw], 1e-6, "adjusted values stay");
                clip.AddKey(4);
                Assert.True(clip.Diagram()[4].IsKey, "frame 4 became a key");
                clip.RemoveKey(4);

                var mid = new float[52];
                var rot = new float[4];
                clip.Evaluate(2.5 / 30.0, mid, rot);
                AssertCoefficients(mid, 52, "evaluate");
                Assert.Near(1.0, Math.Sqrt(rot.Sum(x => (double)x * x)), 1e-3, "evaluated rotation is a unit quaternion");

                string json = Path.Combine(Tmp, "clip.json");
                clip.ExportJson(json);
                using (var back = Clip.ImportJson(json))
                {
                    Assert.Equal(clip.FrameCount, back.FrameCount, "frames after re-import");
                    Assert.Equal(string.Join(",", clip.Names), string.Join(",", back.Names), "names after re-import");
                    var a = new float[52]; var b = new float[52]; var ra = new float[4]; var rb = new float[4];
                    for (int i = 0; i < clip.FrameCount; i++)
                    {
                        clip.FrameValues(i, a, ra);
                        back.FrameValues(i, b, rb);
                        for (int k = 0; k < 52; k++) Assert.Near(a[k], b[k], 1e-6, "frame " + i + " value " + k + " after re-import");
                        for (int k = 0; k < 4; k++) Assert.Near(ra[k], rb[k], 1e-6, "frame " + i + " rotation " + k + " after re-import");
                        Assert.Near(clip.FrameTime(i), back.FrameTime(i), 1e-9, "frame " + i + " time after re-import");
                    }
                    var da = clip.Diagram(); var db = back.Diagram();
                    for (int i = 0; i < da.Length; i++)
                        Assert.True(da[i].Key == db[i].Key && da[i].Adjusted == db[i].Adjusted, "diagram row " + i + " after re-import");
                }

                string csv = Path.Combine(Tmp, "clip.csv");
                clip.ExportLiveLink(csv);
                string header = File.ReadLines(csv).First();
                Assert.True(header.StartsWith("Timecode,BlendShapeCount,"), "Live Link header: " + header.Substring(0, Math.Min(60, header.Length)));
                Assert.True(header.Contains("JawOpen") && header.Contains("HeadYaw"), "Live Link columns");

                if (CharacterPath != null && File.Exists(CharacterPath))
                {
                    string glb = Path.Combine(Tmp, "animated.glb");
                    clip.ExportGlb(CharacterPath, glb);
                    Assert.True(new FileInfo(glb).Length > new FileInfo(CharacterPath).Length, "the animated glb holds more than the character");
                    Assert.Status(ByocStatus.InvalidArgument, () => clip.ExportGlb(CharacterPath, CharacterPath), "exporting over the character");
                }

                // fine-tuning from the log changes the adapter in place
                var ft = adapter.Finetune(logPath, null, 5);
                Assert.Equal(2u, ft.FeedbackSamples, "fine-tuned on the two logged adjustments left after the undo");
                Assert.Equal(1u, adapter.Metrics.Finetunes, "the adapter records the fine-tune");
            }
        }

        [Test]
        static void ClipFromAPicture()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            using (var tracker = OpenTracker(adapter))
            {
                var f = ProcessPhoto(tracker, 0);
                var ramp = Clip.DefaultRamp();
                using (var clip = Clip.FromImage(adapter, f, tracker.Coefficients, null, null, ramp))
                {
                    Assert.True(clip.FrameCount > 2, "a ramp has frames: " + clip.FrameCount);
                    var first = clip.FrameValues(0);
                    Assert.True(first.All(v => Math.Abs(v) < 1e-6), "the ramp starts at rest");
                }
                var none = default(ByocFace);
                Assert.Status(ByocStatus.InvalidArgument, () => Clip.FromImage(adapter, none, tracker.Coefficients), "a picture without a face");
            }
        }

        [Test]
        static void BindingWithDifferentMeshNames()
        {
            using (var adapter = Adapter.Load(AdapterPath))
            {
                var src = adapter.Names;
                var mesh = new[] { "blendShape1.EyeBlink_L", "blendShape1.JawOpen", "Teeth.jawOpen", "blendShape1.Unrelated", "blendShape1.eyeBlinkRight" };
                using (var b = Binding.Create(src, mesh, Binding.UnityScale, Binding.DefaultThreshold))
                {
                    int entries, us, um;
                    b.Counts(out entries, out us, out um);
                    Assert.Equal(4, entries, "bound mesh blendshapes");
                    Assert.Equal(1, um, "unmatched mesh names");
                    Assert.Equal(52 - 3, us, "unmatched source names");
                    Assert.Equal(3, b.UnmatchedMesh()[0], "Unrelated is the unmatched mesh name");
                    Assert.Equal(us, b.UnmatchedSource().Length, "unmatched source indices");
                    var byMesh = b.Entries().ToDictionary(e => (int)e.MeshIndex);
                    int blinkL = Array.IndexOf(src, "eyeBlinkLeft"), jaw = Array.IndexOf(src, "jawOpen");
                    Assert.Equal((uint)blinkL, byMesh[0].SourceIndex, "EyeBlink_L <- eyeBlinkLeft");
                    Assert.Equal(MatchKind.Normalized, byMesh[0].Kind, "EyeBlink_L matched by normalised name");
                    Assert.Equal((uint)jaw, byMesh[1].SourceIndex, "JawOpen <- jawOpen");
                    Assert.Equal((uint)jaw, byMesh[2].SourceIndex, "Teeth.jawOpen <- jawOpen (one output, many meshes)");
                    Assert.Equal(1f, byMesh[0].Multiplier, "default multiplier");

                    var c = new float[52];
                    c[blinkL] = 0.25f;
                    c[jaw] = 0.5f;
                    var w = new float[mesh.Length];
                    w[3] = 7f;
                    b.Apply(c, w);
                    Assert.Near(25, w[0], 1e-4, "EyeBlink_L weight at scale 100");
                    Assert.Near(50, w[1], 1e-4, "JawOpen weight");
                    Assert.Near(50, w[2], 1e-4, "Teeth.jawOpen weight");
                    Assert.Near(7, w[3], 0, "unbound weights keep their values");

                    b.SetOverride(1, 3f, 0.1f, 0f, 1f);
                    b.SetOverride(2, 1f, 0f, 0f, 0.2f);
                    b.Apply(c, w);
                    Assert.Near(100, w[1], 1e-4, "override: clamp(0.5 * 3 + 0.1, 0, 1) * 100");
                    Assert.Near(20, w[2], 1e-4, "override: clamp to max 0.2");
                    Assert.Status(ByocStatus.BufferTooSmall, () => b.Apply(c, new float[2]), "weights for 2 of 5 mesh blendshapes");
                    Assert.Status(ByocStatus.InvalidArgument, () => b.SetOverride(3, 1, 0, 0, 1), "override of an unbound mesh blendshape");
                }
                Assert.Status(ByocStatus.InvalidArgument, () => Binding.Create(new string[0], mesh), "a binding without source names");
                Assert.Status(ByocStatus.InvalidArgument, () => Binding.Create(src, mesh, 0f), "scale 0");
            }
        }

        [Test]
        static void DatasetSaysWhatItLeavesOut()
        {
            var names = new[] { "Fcl_MTH_A", "Fcl_EYE_Iris_Hide", "Fcl_EYE_Close" };
            using (var d = DatasetBuilder.Create("vroid", names, 40, 3, Home))
            {
                var left = d.LeftOut();
                Assert.True(left.Length == 1 && left[0].StartsWith("Fcl_EYE_Iris_Hide: ") && left[0].Contains("visibility toggle"), "the toggle, with why: " + string.Join(" | ", left));
                Assert.True(d.LeftOutReason(0) == "" && d.LeftOutReason(2) == "", "expressions are drawn");
                Assert.Status(ByocStatus.InvalidArgument, () => d.LeftOutReason(3), "a blendshape past the last");
                bool drawn = false;
                for (int i = 0; i < 40; i++)
                {
                    var c = d.Sample(i);
                    Assert.True(c[1] == 0f, "sample " + i + " leaves the toggle at 0");
                    drawn |= c[0] > 0f || c[2] > 0f;
                }
                Assert.True(drawn, "the others are drawn");
            }
        }

        [Test]
        static void TrainerStepsAndFinishes()
        {
            var p = ThePhoto;
            var names = new[] { "jawOpen", "eyeBlinkLeft", "eyeBlinkRight", "mouthSmileLeft" };
            using (var d = DatasetBuilder.Create("photo", names, 12, 3, Home))
            {
                var c = new float[names.Length];
                Assert.Status(ByocStatus.InvalidArgument, () => { var f = PinnedFrame(p); try { d.Add(ref f, c); } finally { UnpinAll(); } }, "a sample before the rest pose");
                // one vertex, far outside the picture: refused before the rest pose, and after it
                // because no landmark lies over it
                float[] screen = { -5000f, -5000f, 1f }, at = { 0f, 0f, 0f }, deltas = new float[3 * names.Length];
                Assert.Status(ByocStatus.InvalidArgument, () => d.SetMesh(screen, at, deltas, true), "a mesh before the rest pose");
                var rest = PinnedFrame(p);
                d.SetRest(ref rest);
                UnpinAll();
                var off = Assert.Status(ByocStatus.InvalidArgument, () => d.SetMesh(screen, at, deltas, true), "a mesh that is not under the face");
                Assert.True(off.NativeMessage.Contains("no vertex under them"), "says why: " + off.NativeMessage);
                Assert.Status(ByocStatus.InvalidArgument, () => d.SetMesh(screen, at, new float[3], true), "deltas of one blendshape for four");
                Assert.Throws<ArgumentException>(() => d.SetMesh(new float[6], at, deltas, true), "screen and rest of different lengths");
                for (int i = 0; i < 12; i++)
                {
                    d.Sample(i, c);
                    Assert.True(c.All(v => v >= 0 && v <= 1), "sample " + i + " in [0, 1]");
                    var f = PinnedFrame(p);
                    d.Add(ref f, c);
                    UnpinAll();
                }
                Assert.Status(ByocStatus.InvalidArgument, () => d.Sample(12), "a sample past the plan");
                int samples, found;
                d.Count(out samples, out found);
                Assert.Equal(12, samples, "samples");
                Assert.Equal(12, found, "found");
                string dir = Path.Combine(Tmp, "dataset");
                d.Save(dir);
                Assert.True(File.Exists(Path.Combine(dir, "manifest.json")), "the dataset folder has its manifest");
                using (var back = DatasetBuilder.Load(dir))
                {
                    int s2, f2;
                    back.Count(out s2, out f2);
                    Assert.Equal(12, s2, "reloaded samples");
                    Assert.Equal("mouthSmileLeft", back.Names[3], "reloaded names");
                }
                Assert.Status(ByocStatus.Io, () => DatasetBuilder.Load(Path.Combine(Tmp, "no-such-dataset")), "a missing dataset folder");

                // the face library beside the models (make builds it before these tests): its
                // ARKit faces have these names, so they join the training
                Assert.Status(ByocStatus.Io, () => d.AddFaceLibrary(Path.Combine(Tmp, "no-such-library")), "a missing library folder");
                Assert.True(d.AddFaceLibrary(Path.Combine(Home, "faces")) >= 1, "the models folder's face library adds faces");

                var o = Trainer.DefaultOptions();
                o.MaxEpochs = 4;
                o.Hidden = 16;
                var bad = o;
                bad.MediapipePrior = 1.5f;
                Assert.Status(ByocStatus.InvalidArgument, () => Trainer.Create(d, bad), "a prior above 1");
                bad = o;
                bad.PriorInLoss = 2;
                Assert.Status(ByocStatus.InvalidArgument, () => Trainer.Create(d, bad), "a flag that is not 0 or 1");
                bad = o;
                bad.Mirror = 3;
                Assert.Status(ByocStatus.InvalidArgument, () => Trainer.Create(d, bad), "a mirror flag that is not 0 or 1");
                o.MediapipePrior = 0.75f;
                o.PriorInLoss = 1;
                using (var t = Trainer.Create(d, o))
                {
                    ByocTrainProgress pr;
                    int guard = 0;
                    do { pr = t.Step(1); guard++; } while (!pr.IsDone && guard < 100);
                    Assert.True(pr.IsDone, "training ends");
                    Assert.True(pr.Epoch <= 4 && pr.MaxEpochs == 4, "epochs " + pr.Epoch + "/" + pr.MaxEpochs);
                    using (var a = t.Finish())
                    {
                        Assert.Equal(4, a.OutputCount, "trained adapter outputs");
                        Assert.Equal("eyeBlinkLeft", a.GetName(1), "trained adapter names");
                        Assert.True(a.Metrics.TestSamples >= 1, "test split evaluated");
                    }
                    Assert.Status(ByocStatus.State, () => t.Finish(), "finishing twice");
                    Assert.Status(ByocStatus.State, () => t.Step(1), "stepping a finished trainer");
                }
            }
            Assert.Status(ByocStatus.InvalidArgument, () => DatasetBuilder.Create("x", new[] { "a" }, 5), "planning 5 samples");
        }

        [Test]
        static void HandlesFromTwoThreads()
        {
            // Different handles on different threads at once; the same handle from a second
            // thread while one is busy gets BYOC_ERR_BUSY (never a race).
            using (var adapter = Adapter.Load(AdapterPath))
            using (var t1 = OpenTracker(adapter))
            using (var t2 = OpenTracker(adapter))
            {
                Exception error = null;
                int busy = 0, ok = 0;
                var threads = new List<Thread>();
                foreach (var t in new[] { t1, t2, t1 })
                {
                    var tracker = t;
                    var th = new Thread(() =>
                    {
                        try
                        {
                            for (int i = 0; i < 3; i++)
                            {
                                try { if (ProcessPhoto(tracker, 0).HasFace) Interlocked.Increment(ref ok); }
                                catch (ByocException e) when (e.Status == ByocStatus.Busy) { Interlocked.Increment(ref busy); }
                            }
                        }
                        catch (Exception e) { error = e; }
                    });
                    threads.Add(th);
                }
                ThePhoto.ToString();
                foreach (var th in threads) th.Start();
                foreach (var th in threads) th.Join();
                if (error != null) throw error;
                Assert.Equal(9, ok + busy, "every call either worked or was refused as busy");
                // t2's thread always works (3); t1's two threads can refuse each other, but
                // every refusal means the other one is inside a working call: at least 2 work
                Assert.True(ok >= 5, "both trackers worked concurrently (" + ok + " ok, " + busy + " busy)");
            }
        }

        [Test]
        static void PanicBoundary()
        {
            if (DebugExports == null) throw new SkipException("no --debug-exports yes|no");
            ByocLibrary.EnsureCompatible();
            if (DebugExports == "no")
            {
                // the release library, as the package ships it: the export must not exist
                Assert.Throws<EntryPointNotFoundException>(() => DebugNative.byoc_debug_panic(), "byoc_debug_panic in a release build");
                return;
            }
            Assert.Equal("yes", DebugExports, "--debug-exports");
            ByocStatus s = DebugNative.byoc_debug_panic();
            Assert.Equal(ByocStatus.Panic, s, "a panic inside an export");
            Assert.True(ByocLibrary.LastError().Contains("internal error"), "the panic's message");
        }
    }
}
