using System;
using Byoc.Interop;
using Unity.Collections;
using Unity.Collections.LowLevel.Unsafe;
using UnityEngine;

namespace Byoc
{
    /// <summary>Unity pictures to the library without copies: Color32[] (GetPixels32: RGBA8, bottom
    /// row first) is pinned with `fixed`, a NativeArray&lt;byte&gt; (GetRawTextureData, readbacks) is
    /// passed by its pointer.</summary>
    public static class UnityFrames
    {
        public static unsafe ByocFace Process(this Tracker tracker, Color32[] pixels, int width, int height, double time)
        {
            if (pixels == null) throw new ArgumentNullException("pixels");
            fixed (Color32* p = pixels)
            {
                return tracker.Process((IntPtr)p, (long)pixels.Length * 4, width, height, width * 4, PixelFormat.Rgba8, true, time);
            }
        }

        /// <summary>RGBA32 texture memory (bottom row first), e.g. Texture2D.GetRawTextureData&lt;byte&gt;().</summary>
        public static unsafe ByocFace Process(this Tracker tracker, NativeArray<byte> rgba, int width, int height, double time)
        {
            IntPtr p = (IntPtr)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(rgba);
            return tracker.Process(p, rgba.Length, width, height, width * 4, PixelFormat.Rgba8, true, time);
        }

        /// <summary>A frame of RGBA32 texture memory (bottom row first) into a recording, tracked by
        /// the tracker's base model; whether it has a face.</summary>
        public static unsafe bool Push(this Recording recording, Tracker tracker, NativeArray<byte> rgba, int width, int height, double time)
        {
            IntPtr p = (IntPtr)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(rgba);
            return recording.Push(tracker, p, rgba.Length, width, height, width * 4, PixelFormat.Rgba8, true, time);
        }

        public static unsafe void SetRest(this DatasetBuilder dataset, NativeArray<byte> rgba, int width, int height)
        {
            IntPtr p = (IntPtr)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(rgba);
            dataset.SetRest(p, rgba.Length, width, height, width * 4, PixelFormat.Rgba8, true);
        }

        public static unsafe bool Add(this DatasetBuilder dataset, NativeArray<byte> rgba, int width, int height, float[] coefficients)
        {
            IntPtr p = (IntPtr)NativeArrayUnsafeUtility.GetUnsafeReadOnlyPtr(rgba);
            return dataset.Add(p, rgba.Length, width, height, width * 4, PixelFormat.Rgba8, true, coefficients);
        }

        /// <summary>Reads any texture (readable or not) into `into` as RGBA32 through a temporary
        /// RenderTexture, scaled to at most maxWidth. Synchronous: for editor tools and one-off
        /// pictures; live sources use FaceSource's async readback.</summary>
        public static Texture2D ReadTexture(Texture source, int maxWidth, Texture2D into)
        {
            int w = source.width, h = source.height;
            if (maxWidth > 0 && w > maxWidth)
            {
                h = Mathf.Max(16, Mathf.RoundToInt(h * (maxWidth / (float)w)));
                w = maxWidth;
            }
            if (into == null || into.width != w || into.height != h || into.format != TextureFormat.RGBA32)
                into = new Texture2D(w, h, TextureFormat.RGBA32, false);
            var rt = RenderTexture.GetTemporary(w, h, 0, RenderTextureFormat.ARGB32);
            var prev = RenderTexture.active;
            Graphics.Blit(source, rt);
            RenderTexture.active = rt;
            into.ReadPixels(new Rect(0, 0, w, h), 0, 0, false);
            into.Apply(false);
            RenderTexture.active = prev;
            RenderTexture.ReleaseTemporary(rt);
            return into;
        }
    }
}
