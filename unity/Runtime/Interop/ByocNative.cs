// The C ABI of libbyoc (include/byoc.h), one to one. No UnityEngine here: this folder is
// compiled on its own (Byoc.Interop.asmdef, noEngineReferences) and by tools/unity_check.sh.
//
// Conventions of the declarations below:
// - size_t is UIntPtr, uint64_t is ulong, uint32_t is uint, double is double;
// - opaque handles going in are SafeHandle subclasses (kept alive for the call), created
//   handles come out as IntPtr and are wrapped at once; optional handles are IntPtr;
// - strings going in are NUL-terminated UTF-8 byte[] (see Utf8), string arrays IntPtr[];
// - every output buffer is a pointer plus its length (pin with `fixed` or GCHandle);
// - optional struct inputs are pointers (null for the library's defaults).
using System;
using System.Runtime.InteropServices;

namespace Byoc.Interop
{
    /// <summary>Status codes of every fallible export (stable numbers, never reused).</summary>
    public enum ByocStatus : uint
    {
        Ok = 0,
        /// <summary>A required pointer was NULL.</summary>
        Null = 1,
        /// <summary>A value out of range, NaN or infinite, a wrong size, an index past the end.</summary>
        InvalidArgument = 2,
        /// <summary>An output buffer is too small; nothing was written except the needed length.</summary>
        BufferTooSmall = 3,
        /// <summary>A file could not be read or written.</summary>
        Io = 4,
        /// <summary>A file is corrupt, truncated, of another version or for another topology.</summary>
        Format = 5,
        /// <summary>ONNX Runtime could not be found or loaded.</summary>
        Runtime = 6,
        /// <summary>A model file is missing or not the expected model.</summary>
        Model = 7,
        Inference = 8,
        /// <summary>An image could not be decoded.</summary>
        Image = 9,
        /// <summary>An external tool (ffmpeg) is missing or failed.</summary>
        Tool = 10,
        /// <summary>An internal error; the handle involved is unusable and should be freed.</summary>
        Panic = 11,
        /// <summary>The handle is freed, of another kind, or not a handle at all.</summary>
        BadHandle = 12,
        /// <summary>Another thread is using this handle right now.</summary>
        Busy = 13,
        /// <summary>The call does not fit the object's state (e.g. a finished trainer).</summary>
        State = 14,
    }

    /// <summary>BYOC_PIXEL_*</summary>
    public enum PixelFormat : uint { Rgb8 = 0, Rgba8 = 1, Bgra8 = 2 }

    /// <summary>BYOC_MATCH_*</summary>
    public enum MatchKind : uint { Exact = 0, Normalized = 1, Fuzzy = 2 }

    /// <summary>BYOC_INTERP_*</summary>
    public enum Interpolation : uint { Linear = 0, Step = 1, CatmullRom = 2 }

    /// <summary>BYOC_EASING_*</summary>
    public enum Easing : uint { Linear = 0, Smooth = 1 }

    /// <summary>BYOC_SMOOTHING_*</summary>
    public enum SmoothingKind : uint { None = 0, OneEuro = 1, Ema = 2 }

    /// <summary>BYOC_NEUTRAL_*</summary>
    public enum NeutralMode : uint { Generic = 0, FirstFace = 1 }

    /// <summary>byoc_adapter_metrics: test-split figures recorded when the adapter was trained.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocAdapterMetrics
    {
        public double TestMae;
        /// <summary>The same for a predictor that always outputs the training mean.</summary>
        public double BaselineMae;
        /// <summary>The same for a predictor that always outputs 0 (stronger on sparse labels).</summary>
        public double ZeroMae;
        /// <summary>TestMae / min(ZeroMae, BaselineMae): below 1 the adapter beats both trivial predictors.</summary>
        public double Ratio;
        /// <summary>MAE over entries whose label is at least 0.1 (NaN when none).</summary>
        public double ActiveMae;
        /// <summary>Mean output where the label is 0 (NaN when none).</summary>
        public double FalseActivation;
        /// <summary>Mean per-channel Pearson r, and over the key channels (NaN when undefined).</summary>
        public double MeanR;
        public double KeyR;
        public double ValMae;
        public uint Epochs;
        public uint TestSamples;
        public uint Finetunes;
    }

    /// <summary>byoc_frame: a picture in memory (data_len bytes, rows stride bytes apart).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocFrame
    {
        public IntPtr Data;
        public UIntPtr DataLen;
        public uint Width;
        public uint Height;
        public uint Stride;
        public PixelFormat Format;
        /// <summary>1 when the first row is the bottom one (Unity textures).</summary>
        public uint BottomUp;

        /// <summary>A frame over memory the caller keeps alive (and pinned) for the call.</summary>
        public static ByocFrame Create(IntPtr data, long length, int width, int height, int stride, PixelFormat format, bool bottomUp)
        {
            if (length < 0) throw new ArgumentOutOfRangeException("length");
            if (width <= 0) throw new ArgumentOutOfRangeException("width");
            if (height <= 0) throw new ArgumentOutOfRangeException("height");
            if (stride <= 0) throw new ArgumentOutOfRangeException("stride");
            ByocFrame f;
            f.Data = data;
            f.DataLen = (UIntPtr)(ulong)length;
            f.Width = (uint)width;
            f.Height = (uint)height;
            f.Stride = (uint)stride;
            f.Format = format;
            f.BottomUp = bottomUp ? 1u : 0u;
            return f;
        }

        public static int BytesPerPixel(PixelFormat format)
        {
            return format == PixelFormat.Rgb8 ? 3 : 4;
        }
    }

    /// <summary>byoc_train_options</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocTrainOptions
    {
        /// <summary>Hidden layer width (256).</summary>
        public uint Hidden;
        public uint MaxEpochs;
        /// <summary>Stop after this many epochs without a better validation MAE.</summary>
        public uint Patience;
        public float LearningRate;
        public ulong Seed;
        /// <summary>Weight of MediaPipe's own scores in the outputs that carry their ARKit
        /// names, 0 to 1 (0.5; 0: the adapter alone).</summary>
        public float MediapipePrior;
        /// <summary>1: train through the prior (the loss on the mixed output); 0 (the
        /// default): mix it in only when predicting.</summary>
        public uint PriorInLoss;
        /// <summary>1 (the default): also train on the mirror image of every render, its
        /// left/right blendshapes swapped (the pairs checked on the mesh given to SetMesh, else by
        /// name); 0: not.</summary>
        public uint Mirror;
    }

    /// <summary>byoc_train_progress</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocTrainProgress
    {
        public uint Epoch;
        public uint MaxEpochs;
        public double TrainLoss;
        public double ValMae;
        public double BestValMae;
        /// <summary>1 when training has ended (finish it then).</summary>
        public uint Done;

        public bool IsDone { get { return Done != 0; } }
    }

    /// <summary>byoc_finetune_report</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocFinetuneReport
    {
        public uint FeedbackSamples;
        public uint RehearsalSamples;
        public uint Epochs;
        public double FinalLoss;
        /// <summary>1 when the log's last line was torn (a crash mid-write) and skipped.</summary>
        public uint TornTail;
    }

    /// <summary>byoc_binding_entry: weight = clamp(c * multiplier + offset, min, max) * scale.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocBindingEntry
    {
        public uint MeshIndex;
        public uint SourceIndex;
        public MatchKind Kind;
        public float Similarity;
        public float Multiplier;
        public float Offset;
        public float Min;
        public float Max;
    }

    /// <summary>byoc_smoothing: One Euro cutoffs in Hz and beta; EMA weights of the previous value.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocSmoothing
    {
        public SmoothingKind Kind;
        public float MinCutoff;
        public float Beta;
        public float DCutoff;
        public float HeadMinCutoff;
        public float HeadBeta;
        public float EmaExpression;
        public float EmaHead;
    }

    /// <summary>byoc_clip_options</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocClipOptions
    {
        /// <summary>A keyframe every KeyEvery frames (5), plus the first, the last and the user's.</summary>
        public uint KeyEvery;
        public Interpolation Interpolation;
        public ByocSmoothing Smoothing;
    }

    /// <summary>byoc_ramp: a picture as a clip (0 -> peak over rise s, held hold s, back over fall s).</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocRamp
    {
        public double Rise;
        public double Hold;
        public double Fall;
        public Easing Easing;
        public double Fps;
    }

    /// <summary>byoc_face: what one frame gave. rotation[4] and translation[3] are spelled out.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocFace
    {
        public uint Found;
        /// <summary>Face-presence probability.</summary>
        public float Score;
        /// <summary>This frame's head pose in degrees (what the adapter saw).</summary>
        public float Yaw;
        public float Pitch;
        public float Roll;
        /// <summary>Smoothed head rotation (x, y, z, w), right-handed camera frame. Unity: (-x, -y, z, w).</summary>
        public float RotationX;
        public float RotationY;
        public float RotationZ;
        public float RotationW;
        /// <summary>Head position in image pixels (x right, y down) and relative depth.</summary>
        public float TranslationX;
        public float TranslationY;
        public float TranslationZ;
        /// <summary>Image pixels per reference unit (one outer inter-ocular distance).</summary>
        public float Scale;
        /// <summary>How many coefficients were written (the adapter's outputs; 0 without one).</summary>
        public uint CoefficientCount;

        public bool HasFace { get { return Found != 0; } }
    }

    /// <summary>byoc_diagram_row: one row of the frame diagram.</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocDiagramRow
    {
        /// <summary>Mean final coefficient of the frame.</summary>
        public float Mean;
        public uint Key;
        public uint Adjusted;

        public bool IsKey { get { return Key != 0; } }
        public bool IsAdjusted { get { return Adjusted != 0; } }
    }

    /// <summary>byoc_tracker_options</summary>
    [StructLayout(LayoutKind.Sequential)]
    public struct ByocTrackerOptions
    {
        /// <summary>ONNX Runtime intra-op threads (1-2 on a laptop next to a game engine).</summary>
        public uint Threads;
        /// <summary>1: every frame is an unrelated picture (no tracking between frames).</summary>
        public uint Still;
        public ByocSmoothing Smoothing;
        public NeutralMode Neutral;
    }

    /// <summary>Every export of include/byoc.h. Prefer the wrapper classes (Tracker, Adapter, ...).</summary>
    public static unsafe class ByocNative
    {
#if UNITY_IOS && !UNITY_EDITOR
        public const string Lib = "__Internal";
#else
        public const string Lib = "byoc";
#endif

        /// <summary>BYOC_ABI_VERSION of the header these declarations follow.</summary>
        public const uint BYOC_ABI_VERSION = 13;

        public const uint BYOC_PIXEL_RGB8 = 0;
        public const uint BYOC_PIXEL_RGBA8 = 1;
        public const uint BYOC_PIXEL_BGRA8 = 2;
        public const uint BYOC_MATCH_EXACT = 0;
        public const uint BYOC_MATCH_NORMALIZED = 1;
        public const uint BYOC_MATCH_FUZZY = 2;
        public const uint BYOC_INTERP_LINEAR = 0;
        public const uint BYOC_INTERP_STEP = 1;
        public const uint BYOC_INTERP_CATMULL_ROM = 2;
        public const uint BYOC_EASING_LINEAR = 0;
        public const uint BYOC_EASING_SMOOTH = 1;
        public const uint BYOC_SMOOTHING_NONE = 0;
        public const uint BYOC_SMOOTHING_ONE_EURO = 1;
        public const uint BYOC_SMOOTHING_EMA = 2;
        public const uint BYOC_NEUTRAL_GENERIC = 0;
        public const uint BYOC_NEUTRAL_FIRST_FACE = 1;
        public const uint BYOC_CLIP_NEUTRAL_AUTO = 0;
        public const uint BYOC_CLIP_NEUTRAL_GENERIC = 1;
        public const uint BYOC_CLIP_NEUTRAL_FRAME = 2;
        public const uint BYOC_CLIP_NEUTRAL_STORED = 3;

        /// <summary>The widest hidden layer byoc_trainer_new accepts.</summary>
        public const uint BYOC_MAX_HIDDEN = 4096;
        /// <summary>The most names on either side of byoc_binding_new.</summary>
        public const uint BYOC_BINDING_MAX_NAMES = 1024;
        /// <summary>The longest name byoc_binding_new accepts, in UTF-8 bytes.</summary>
        public const uint BYOC_BINDING_MAX_NAME_BYTES = 256;
        /// <summary>Longer names (normalised, in characters) bind exactly or by normalised name only.</summary>
        public const uint BYOC_BINDING_MAX_FUZZY_CHARS = 64;
        /// <summary>The largest magnitude of byoc_binding_new's scale and of byoc_binding_set_override's values (weights stay within 1e12).</summary>
        public const float BYOC_BINDING_MAX_MAGNITUDE = 1e6f;
        /// <summary>The most frames byoc_clip_new_from_image makes ((rise + hold + fall) * fps + 1).</summary>
        public const uint BYOC_MAX_PICTURE_FRAMES = 100000;
        /// <summary>The most faces a head-turn take keeps (about 20 s at 30 fps).</summary>
        public const uint BYOC_MAX_HEAD_TURN_FRAMES = 600;

        /// <summary>The layout version of features and stored neutrals (a neutral of another one is not loaded).</summary>
        public const uint BYOC_FEATURE_VERSION = 4;
        /// <summary>Expression features per frame (feature layout 4: 1404 landmark offsets, then 52 blendshape scores).</summary>
        public const uint BYOC_FEATURE_LEN = 1456;
        /// <summary>Values of a stored neutral face (468 points x xyz, then its 52 blendshape scores).</summary>
        public const uint BYOC_NEUTRAL_LEN = 1456;
        public const int FeatureLength = (int)BYOC_FEATURE_LEN;
        public const int NeutralLength = (int)BYOC_NEUTRAL_LEN;
        /// <summary>Landmark values per frame (468 x xyz).</summary>
        public const int LandmarkLength = 468 * 3;

        const CallingConvention Cdecl = CallingConvention.Cdecl;

        // ---- library -------------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern uint byoc_abi_version();

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern UIntPtr byoc_last_error(byte* buf, UIntPtr len);

        // ---- adapter -------------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_load(byte[] path, out IntPtr adapter);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_save(AdapterHandle adapter, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_adapter_free(IntPtr adapter);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_output_count(AdapterHandle adapter, out UIntPtr count);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_name(AdapterHandle adapter, UIntPtr index, byte* buf, UIntPtr len, UIntPtr* needed);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_predict(AdapterHandle adapter, float* features, UIntPtr featuresLen, float* pose, float* output, UIntPtr outputLen);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_get_metrics(AdapterHandle adapter, out ByocAdapterMetrics metrics);

        // ---- dataset and training ------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_new(byte[] character, IntPtr[] names, UIntPtr count, UIntPtr planned, ulong seed, byte[] modelsDir, byte[] ortLibrary, out IntPtr dataset);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_dataset_free(IntPtr dataset);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_sample(DatasetHandle dataset, UIntPtr index, float* output, UIntPtr len);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_set_rest(DatasetHandle dataset, ref ByocFrame frame);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_add(DatasetHandle dataset, ref ByocFrame frame, float* coefficients, UIntPtr count, uint* found);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_count(DatasetHandle dataset, UIntPtr* samples, UIntPtr* found);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_load(byte[] dir, byte[] modelsDir, byte[] ortLibrary, out IntPtr dataset);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_set_mesh(DatasetHandle dataset, float* screen, float* rest, UIntPtr vertices, float* deltas, UIntPtr deltasLen, uint bottomUp, UIntPtr* moving);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_add_face_library(DatasetHandle dataset, byte[] dir, UIntPtr* faces);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_blendshape_count(DatasetHandle dataset, out UIntPtr count);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_name(DatasetHandle dataset, UIntPtr index, byte* buf, UIntPtr len, UIntPtr* needed);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_left_out(DatasetHandle dataset, UIntPtr index, byte* buf, UIntPtr len, UIntPtr* needed);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_dataset_save(DatasetHandle dataset, byte[] dir);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_train_options_default(out ByocTrainOptions options);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_trainer_new(DatasetHandle dataset, ByocTrainOptions* options, out IntPtr trainer);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_trainer_step(TrainerHandle trainer, uint epochs, out ByocTrainProgress progress);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_trainer_finish(TrainerHandle trainer, out IntPtr adapter);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_trainer_free(IntPtr trainer);

        /// <summary>rehearsal: a dataset handle or IntPtr.Zero.</summary>
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_adapter_finetune(AdapterHandle adapter, byte[] feedbackLog, IntPtr rehearsal, uint epochs, ByocFinetuneReport* report);

        // ---- binding -------------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_new(IntPtr[] sourceNames, UIntPtr sourceCount, IntPtr[] meshNames, UIntPtr meshCount, float scale, float threshold, out IntPtr binding);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_binding_free(IntPtr binding);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_counts(BindingHandle binding, UIntPtr* entries, UIntPtr* unmatchedSource, UIntPtr* unmatchedMesh);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_get_entry(BindingHandle binding, UIntPtr index, out ByocBindingEntry entry);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_unmatched(BindingHandle binding, uint which, uint* output, UIntPtr len);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_set_override(BindingHandle binding, UIntPtr meshIndex, float multiplier, float offset, float min, float max);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_binding_apply(BindingHandle binding, float* coefficients, UIntPtr count, float* weights, UIntPtr weightsLen);

        // ---- clip ----------------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_options_default(out ByocClipOptions options);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_ramp_default(out ByocRamp ramp);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_new(AdapterHandle adapter, ByocClipOptions* options, out IntPtr clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_new_from_image(AdapterHandle adapter, ByocClipOptions* options, ref ByocFace face, float* coefficients, UIntPtr count, float* features, UIntPtr featuresLen, ByocRamp* ramp, out IntPtr clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_clip_free(IntPtr clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_push(ClipHandle clip, double time, ByocFace* face, float* coefficients, UIntPtr count, float* features, UIntPtr featuresLen);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_frame_count(ClipHandle clip, out UIntPtr count);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_blendshape_count(ClipHandle clip, out UIntPtr count);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_name(ClipHandle clip, UIntPtr index, byte* buf, UIntPtr len, UIntPtr* needed);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_blendshape_index(ClipHandle clip, byte[] name, out UIntPtr index);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_timing(ClipHandle clip, UIntPtr index, double* time, double* duration, double* fps);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_evaluate(ClipHandle clip, double time, float* coefficients, UIntPtr len, float* rotation);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_frame_values(ClipHandle clip, UIntPtr index, float* coefficients, UIntPtr len, float* rotation);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_auto_values(ClipHandle clip, UIntPtr index, float* coefficients, UIntPtr len);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_set_interpolation(ClipHandle clip, Interpolation interp);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_set_key_every(ClipHandle clip, uint keyEvery);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_set_smoothing(ClipHandle clip, ref ByocSmoothing smoothing);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_add_key(ClipHandle clip, UIntPtr frame);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_remove_key(ClipHandle clip, UIntPtr frame);

        /// <summary>log: a feedback handle or IntPtr.Zero.</summary>
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_adjust(ClipHandle clip, UIntPtr frame, UIntPtr blendshape, float value, IntPtr log, uint* logged);

        /// <summary>log: the feedback handle the adjustment went to (its sample is retracted), or IntPtr.Zero.</summary>
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_undo(ClipHandle clip, IntPtr log, uint* undone);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_preference(ClipHandle clip, float* output, UIntPtr len);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_apply_preference(ClipHandle clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_clear_preference(ClipHandle clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_diagram(ClipHandle clip, ByocDiagramRow* rows, UIntPtr len);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_export_json(ClipHandle clip, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_import_json(byte[] path, out IntPtr clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_export_live_link(ClipHandle clip, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_clip_export_glb(ClipHandle clip, byte[] characterGlb, byte[] outPath);

        // ---- feedback log --------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_feedback_open(byte[] path, ClipHandle clip, out IntPtr log);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_feedback_free(IntPtr log);

        // ---- tracker -------------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_options_default(out ByocTrackerOptions options);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_new(byte[] modelsDir, byte[] ortLibrary, ByocTrackerOptions* options, out IntPtr tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_tracker_free(IntPtr tracker);

        /// <summary>adapter: an adapter handle, or IntPtr.Zero to unload.</summary>
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_set_adapter(TrackerHandle tracker, IntPtr adapter);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_output_count(TrackerHandle tracker, out UIntPtr count);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_process(TrackerHandle tracker, ref ByocFrame frame, double time, out ByocFace face,
            float* coefficients, UIntPtr coefficientsLen, float* landmarks, UIntPtr landmarksLen, float* features, UIntPtr featuresLen);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_calibrate(TrackerHandle tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_reset(TrackerHandle tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_get_neutral(TrackerHandle tracker, float* output, UIntPtr len, uint* calibrated);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_set_neutral(TrackerHandle tracker, float* neutral, UIntPtr len);

        // ---- a performer's range -------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern UIntPtr byoc_range_expression_count();

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_range_expression(UIntPtr index, byte* name, UIntPtr nameLen, UIntPtr* nameNeeded, byte* prompt, UIntPtr promptLen, UIntPtr* promptNeeded);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_begin(TrackerHandle tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_capture(TrackerHandle tracker, byte[] expression, float weight);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_finish(TrackerHandle tracker, out uint unread);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_save(TrackerHandle tracker, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_load(TrackerHandle tracker, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_range_state(TrackerHandle tracker, out uint active, out uint taking);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_begin(TrackerHandle tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_finish(TrackerHandle tracker, out uint frames, float* spread, UIntPtr spreadLen);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_clear(TrackerHandle tracker);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_state(TrackerHandle tracker, out uint active, out uint taking, out uint frames);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_save(TrackerHandle tracker, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_tracker_head_turns_load(TrackerHandle tracker, byte[] path);

        // ---- recording -----------------------------------------------------------------
        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_new(AdapterHandle adapter, uint neutral, uint neutralFrame, float* stored, UIntPtr storedLen, ByocClipOptions* options, out IntPtr recording);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern void byoc_recording_free(IntPtr recording);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_push(RecordingHandle recording, TrackerHandle tracker, ref ByocFrame frame, double time, out uint found);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_counts(RecordingHandle recording, out UIntPtr frames, out UIntPtr faces);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_finish(RecordingHandle recording, uint picture, ByocRamp* ramp, out IntPtr clip);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_set_range(RecordingHandle recording, byte[] path);

        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]
        public static extern ByocStatus byoc_recording_set_head_turns(RecordingHandle recording, uint first, uint count);
    }
}
