using System;
using System.IO;
using System.Runtime.InteropServices;
using Byoc.Interop;
using NUnit.Framework;
using UnityEngine;

namespace Byoc.Tests
{
    /// <summary>Layouts of the ABI structs (no native library needed) and small conversions.</summary>
    public class InteropLayoutTests
    {
        [Test]
        public void StructSizesMatchTheHeader()
        {
            int p = IntPtr.Size;
            Assert.AreEqual(56, Marshal.SizeOf(typeof(ByocFace)), "byoc_face");
            Assert.AreEqual(32, Marshal.SizeOf(typeof(ByocSmoothing)), "byoc_smoothing");
            Assert.AreEqual(44, Marshal.SizeOf(typeof(ByocTrackerOptions)), "byoc_tracker_options");
            Assert.AreEqual(40, Marshal.SizeOf(typeof(ByocClipOptions)), "byoc_clip_options");
            Assert.AreEqual(32, Marshal.SizeOf(typeof(ByocBindingEntry)), "byoc_binding_entry");
            Assert.AreEqual(12, Marshal.SizeOf(typeof(ByocDiagramRow)), "byoc_diagram_row");
            Assert.AreEqual(32, Marshal.SizeOf(typeof(ByocTrainOptions)), "byoc_train_options");
            Assert.AreEqual(p == 8 ? 40 : 28, Marshal.SizeOf(typeof(ByocFrame)), "byoc_frame");
            Assert.AreEqual(p, (int)Marshal.OffsetOf(typeof(ByocFrame), "DataLen"), "byoc_frame.data_len");
            Assert.AreEqual(20, (int)Marshal.OffsetOf(typeof(ByocFace), "RotationX"), "byoc_face.rotation");
            Assert.AreEqual(36, (int)Marshal.OffsetOf(typeof(ByocFace), "TranslationX"), "byoc_face.translation");
        }

        [Test]
        public void HeadRotationBecomesLeftHanded()
        {
            Quaternion q = HeadPose.ToUnity(0.1f, 0.2f, 0.3f, 0.927f);
            Assert.AreEqual(-0.1f, q.x, 1e-6f);
            Assert.AreEqual(-0.2f, q.y, 1e-6f);
            Assert.AreEqual(0.3f, q.z, 1e-6f);
            Assert.AreEqual(0.927f, q.w, 1e-6f);
            // seen from a character facing +Z: a half turn about Y conjugates the rotation
            Quaternion c = HeadPose.ForCharacterFacingPositiveZ(q);
            Quaternion half = Quaternion.Euler(0f, 180f, 0f);
            Quaternion expected = half * q * Quaternion.Inverse(half);
            Assert.AreEqual(1f, Mathf.Abs(Quaternion.Dot(c, expected)), 1e-5f);
        }

        [Test]
        public void NeutralStoreRoundTrips()
        {
            string path = Path.Combine(Application.temporaryCachePath, "byoc_tests", "neutral_test.bin");
            var v = new float[ByocNative.NeutralLength];
            for (int i = 0; i < v.Length; i++) v[i] = i * 0.001f;
            NeutralStore.Save(path, v);
            float[] back = NeutralStore.Load(path);
            Assert.IsNotNull(back);
            CollectionAssert.AreEqual(v, back);
            File.WriteAllText(path, "junk");
            Assert.IsNull(NeutralStore.Load(path), "a file that is not a neutral is ignored");
            // a neutral of another ABI version (another landmark model) is not loaded
            NeutralStore.Save(path, v);
            byte[] bytes = File.ReadAllBytes(path);
            BitConverter.GetBytes(ByocNative.BYOC_ABI_VERSION + 1).CopyTo(bytes, 8);
            File.WriteAllBytes(path, bytes);
            Assert.IsNull(NeutralStore.Load(path), "a neutral of another version is ignored");
            NeutralStore.Delete(path);
            Assert.IsNull(NeutralStore.Load(path));
        }

        [Test]
        public void Utf8StringsAreNulTerminated()
        {
            byte[] b = Utf8.Z("blendShape1.jawOpen é");
            Assert.AreEqual(0, b[b.Length - 1]);
            Assert.AreEqual("blendShape1.jawOpen é", System.Text.Encoding.UTF8.GetString(b, 0, b.Length - 1));
            Assert.IsNull(Utf8.Z(null));
            Assert.Throws<ArgumentException>(() => Utf8.Z("a\0b"));
        }
    }
}
