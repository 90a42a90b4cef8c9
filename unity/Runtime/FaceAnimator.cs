using System;
using System.Collections;
using System.Runtime.InteropServices;
using System.Threading;
using Byoc.Interop;
using UnityEngine;

namespace Byoc
{
    /// <summary>Live facial animation: frames from a FaceSource through the tracker (base model +
    /// adapter + smoothing) to coefficients and a head rotation, which BlendshapeDrivers put on the
    /// character. Owns its native handles: opened in OnEnable, freed in OnDisable (Unity never
    /// unloads native plugins and keeps static state across play sessions).
    ///
    /// Threads: with processOnWorkerThread the tracker runs on one worker thread (frames are
    /// copied once into a reused buffer; the newest frame wins), and every other use of the
    /// tracker (Calibrate, ClearCalibration) takes the same lock, so the handle is never used by
    /// two threads at once. Results are published to the main thread in Update.</summary>
    [AddComponentMenu("BYOC/Face Animator")]
    [DefaultExecutionOrder(-50)]
    public class FaceAnimator : MonoBehaviour
    {
        [Header("Input")]
        public FaceSource source;
        [Tooltip("Every frame is an unrelated picture (photos); off for video and webcams.")]
        public bool stillImages;

        [Header("Adapter (one of)")]
        public ByocAdapterAsset adapterAsset;
        [Tooltip("A .byoc file: absolute, or relative to StreamingAssets.")]
        public string adapterPath = "";

        [Header("Base model")]
        [Tooltip("Model folder (absolute or relative to StreamingAssets); empty: StreamingAssets/BYOC, the package's Models~ in the Editor, then the library's own search.")]
        public string modelsFolder = "";
        [Range(1, 8)] public int threads = 1;
        public bool processOnWorkerThread = true;

        [Header("Smoothing")]
        public SmoothingKind smoothing = SmoothingKind.OneEuro;
        [Tooltip("One Euro: cutoff frequency at rest (Hz); lower is smoother.")]
        public float minCutoff = 1f;
        [Tooltip("One Euro: how fast the cutoff rises with speed; higher is snappier.")]
        public float beta = 0.5f;
        public float derivativeCutoff = 1f;
        public float headMinCutoff = 1f;
        public float headBeta = 0.5f;
        [Tooltip("EMA: weight of the previous value for expressions (the paper's 0.6).")]
        [Range(0f, 0.99f)] public float emaExpression = 0.6f;
        [Tooltip("EMA: weight of the previous value for the head (the paper's 0.8).")]
        [Range(0f, 0.99f)] public float emaHead = 0.8f;

        [Header("Neutral")]
        [Tooltip("Calibrated neutral faces are saved per user id under persistentDataPath/BYOC.")]
        public string userId = "default";
        public bool persistNeutral = true;
        [Tooltip("Key that calibrates the neutral (None: call Calibrate() from your UI).")]
        public KeyCode calibrateKey = KeyCode.None;

        /// <summary>Raised on the main thread after new results were published (in LateUpdate,
        /// after animation, so drivers win over an Animator).</summary>
        public event Action<FaceAnimator> Updated;

        // results (main thread)
        public bool IsRunning { get { return _tracker != null; } }
        public bool HasFace { get; private set; }
        public ByocFace LastFace { get; private set; }
        public string[] BlendshapeNames { get; private set; }
        /// <summary>Coefficients of the last face (adapter output order), reused between frames.</summary>
        public float[] Coefficients { get; private set; }
        /// <summary>Head rotation in Unity's convention (the library's x, y, z, w as -x, -y, z, w).</summary>
        public Quaternion HeadRotation { get; private set; }
        public bool IsCalibrated { get; private set; }
        public string LastError { get; private set; }
        public int FramesProcessed { get; private set; }

        Adapter _adapter;
        Tracker _tracker;
        readonly object _trackerLock = new object();
        readonly object _resultLock = new object();
        string _neutralPath;
        double _lastTime = double.NegativeInfinity;
        bool _resetPending;

        // published by the processing thread under _resultLock
        float[] _resultCoefs = new float[0];
        ByocFace _resultFace;
        bool _resultFresh;
        int _resultCount;
        string _resultError;

        // worker
        Thread _worker;
        AutoResetEvent _signal;
        volatile bool _stop;
        readonly object _gate = new object();
        byte[] _pendingBuf = new byte[0], _workBuf = new byte[0];
        FaceFrame _pendingMeta;
        bool _hasPending;

        public ByocTrackerOptions BuildOptions()
        {
            var o = Tracker.DefaultOptions();
            o.Threads = (uint)Mathf.Clamp(threads, 1, 64);
            o.Still = stillImages ? 1u : 0u;
            o.Smoothing.Kind = smoothing;
            o.Smoothing.MinCutoff = minCutoff;
            o.Smoothing.Beta = beta;
            o.Smoothing.DCutoff = derivativeCutoff;
            o.Smoothing.HeadMinCutoff = headMinCutoff;
            o.Smoothing.HeadBeta = headBeta;
            o.Smoothing.EmaExpression = emaExpression;
            o.Smoothing.EmaHead = emaHead;
            return o;
        }

        void OnEnable()
        {
            StartCoroutine(StartRoutine());
        }

        IEnumerator StartRoutine()
        {
            if (ByocModels.NeedsPreparation && string.IsNullOrEmpty(modelsFolder))
                yield return ByocModels.Prepare(e => LastError = e);
            if (!isActiveAndEnabled) yield break;
            try
            {
                Open();
            }
            catch (Exception e)
            {
                LastError = e.Message;
                Debug.LogError("BYOC: " + e.Message, this);
                Close();
            }
        }

        /// <summary>Opens the tracker and the adapter (OnEnable does it; call again after changing settings).</summary>
        public void Open()
        {
            Close();
            _adapter = LoadAdapter();
            _tracker = Tracker.Open(ByocModels.Resolve(modelsFolder), null, BuildOptions());
            _tracker.SetAdapter(_adapter);
            BlendshapeNames = _adapter.Names;
            Coefficients = new float[BlendshapeNames.Length];
            _resultCoefs = new float[BlendshapeNames.Length];
            HeadRotation = Quaternion.identity;
            _lastTime = double.NegativeInfinity;
            _neutralPath = NeutralStore.PathFor(userId);
            IsCalibrated = false;
            if (persistNeutral)
            {
                float[] saved = NeutralStore.Load(_neutralPath);
                if (saved != null)
                {
                    try
                    {
                        _tracker.SetNeutral(saved);
                        IsCalibrated = true;
                    }
                    catch (ByocException e)
                    {
                        Debug.LogWarning("BYOC: ignoring the saved neutral " + _neutralPath + ": " + e.NativeMessage, this);
                    }
                }
            }
            if (processOnWorkerThread && Application.platform != RuntimePlatform.WebGLPlayer)
            {
                _stop = false;
                _signal = new AutoResetEvent(false);
                _worker = new Thread(WorkerLoop) { IsBackground = true, Name = "BYOC tracker" };
                _worker.Start();
            }
            if (source != null) source.FrameReady += OnFrame;
            LastError = null;
        }

        Adapter LoadAdapter()
        {
            if (adapterAsset != null) return adapterAsset.Load();
            if (string.IsNullOrEmpty(adapterPath))
                throw new InvalidOperationException("FaceAnimator " + name + " has no adapter: set adapterAsset or adapterPath.");
            string p = System.IO.Path.IsPathRooted(adapterPath) ? adapterPath : System.IO.Path.Combine(Application.streamingAssetsPath, adapterPath);
            return Adapter.Load(p);
        }

        /// <summary>Stops the worker and frees every native handle (OnDisable / OnDestroy do it).</summary>
        public void Close()
        {
            if (source != null) source.FrameReady -= OnFrame;
            if (_worker != null)
            {
                _stop = true;
                _signal.Set();
                if (!_worker.Join(5000)) Debug.LogWarning("BYOC: the tracker thread did not stop in time.", this);
                _worker = null;
            }
            if (_signal != null)
            {
                _signal.Close();
                _signal = null;
            }
            lock (_trackerLock)
            {
                if (_tracker != null) _tracker.Dispose();
                _tracker = null;
            }
            if (_adapter != null) _adapter.Dispose();
            _adapter = null;
            HasFace = false;
        }

        void OnDisable()
        {
            StopAllCoroutines();
            Close();
        }

        void OnDestroy()
        {
            Close();
        }

        void OnFrame(FaceFrame f)
        {
            if (_tracker == null) return;
            double t = f.Time;
            if (t < _lastTime)
            {
                // a video looped or was rewound: start tracking afresh
                if (t < _lastTime - 0.25) _resetPending = true;
                else t = _lastTime;
            }
            _lastTime = t;
            f.Time = t;
            if (_worker != null)
            {
                lock (_gate)
                {
                    if (_pendingBuf.Length < f.Length) _pendingBuf = new byte[f.Length];
                    Marshal.Copy(f.Data, _pendingBuf, 0, f.Length);
                    _pendingMeta = f;
                    _hasPending = true;
                }
                _signal.Set();
            }
            else
            {
                ProcessFrame(f);
            }
        }

        void WorkerLoop()
        {
            while (!_stop)
            {
                _signal.WaitOne();
                if (_stop) break;
                FaceFrame meta;
                lock (_gate)
                {
                    if (!_hasPending) continue;
                    byte[] tmp = _workBuf;
                    _workBuf = _pendingBuf;
                    _pendingBuf = tmp;
                    meta = _pendingMeta;
                    _hasPending = false;
                }
                ProcessBuffer(_workBuf, meta);
            }
        }

        unsafe void ProcessBuffer(byte[] buffer, FaceFrame meta)
        {
            fixed (byte* p = buffer)
            {
                meta.Data = (IntPtr)p;
                ProcessFrame(meta);
            }
        }

        void ProcessFrame(FaceFrame f)
        {
            try
            {
                ByocFace face;
                lock (_trackerLock)
                {
                    if (_tracker == null) return;
                    if (_resetPending)
                    {
                        _tracker.Reset();
                        _resetPending = false;
                    }
                    ByocFrame nf = f.ToNative();
                    face = _tracker.Process(ref nf, f.Time);
                    lock (_resultLock)
                    {
                        _resultFace = face;
                        if (face.HasFace)
                        {
                            float[] c = _tracker.Coefficients;
                            if (_resultCoefs.Length != c.Length) _resultCoefs = new float[c.Length];
                            Array.Copy(c, _resultCoefs, c.Length);
                        }
                        _resultFresh = true;
                        _resultCount++;
                    }
                }
            }
            catch (Exception e)
            {
                lock (_resultLock) _resultError = e.Message;
            }
        }

        void Update()
        {
            if (calibrateKey != KeyCode.None && Input.GetKeyDown(calibrateKey)) Calibrate();
        }

        void LateUpdate()
        {
            bool fresh = false;
            lock (_resultLock)
            {
                if (_resultError != null)
                {
                    LastError = _resultError;
                    Debug.LogWarning("BYOC: " + _resultError, this);
                    _resultError = null;
                }
                if (_resultFresh)
                {
                    fresh = true;
                    _resultFresh = false;
                    LastFace = _resultFace;
                    FramesProcessed = _resultCount;
                    if (_resultFace.HasFace)
                    {
                        if (Coefficients == null || Coefficients.Length != _resultCoefs.Length) Coefficients = new float[_resultCoefs.Length];
                        Array.Copy(_resultCoefs, Coefficients, _resultCoefs.Length);
                    }
                }
            }
            if (!fresh) return;
            HasFace = LastFace.HasFace;
            if (HasFace) HeadRotation = HeadPose.ToUnity(LastFace);
            var handler = Updated;
            if (handler != null) handler(this);
        }

        /// <summary>Makes the current face the neutral (ask the user to relax and look at the
        /// camera first) and saves it for this user. False when no face was seen yet.</summary>
        public bool Calibrate()
        {
            if (_tracker == null) return false;
            var neutral = new float[ByocNative.NeutralLength];
            try
            {
                lock (_trackerLock)
                {
                    _tracker.Calibrate();
                    _tracker.GetNeutral(neutral);
                }
            }
            catch (ByocException e)
            {
                LastError = e.NativeMessage;
                Debug.LogWarning("BYOC: calibration failed: " + e.NativeMessage, this);
                return false;
            }
            IsCalibrated = true;
            if (persistNeutral)
            {
                try { NeutralStore.Save(_neutralPath ?? NeutralStore.PathFor(userId), neutral); }
                catch (Exception e) { Debug.LogWarning("BYOC: could not save the neutral: " + e.Message, this); }
            }
            return true;
        }

        /// <summary>Back to the generic neutral; forgets the saved one.</summary>
        public void ClearCalibration()
        {
            if (_tracker != null)
            {
                lock (_trackerLock) _tracker.Reset();
            }
            IsCalibrated = false;
            NeutralStore.Delete(_neutralPath ?? NeutralStore.PathFor(userId));
        }
    }

    /// <summary>Head pose conventions. The library's rotation is right-handed (camera frame: x right,
    /// y up, z towards the viewer); Unity is left-handed with z forward: (x, y, z, w) -> (-x, -y, z, w).</summary>
    public static class HeadPose
    {
        public static Quaternion ToUnity(float x, float y, float z, float w)
        {
            return new Quaternion(-x, -y, z, w);
        }

        public static Quaternion ToUnity(ByocFace face)
        {
            return ToUnity(face.RotationX, face.RotationY, face.RotationZ, face.RotationW);
        }

        /// <summary>From an (x, y, z, w) array (Clip.Evaluate / FrameValues).</summary>
        public static Quaternion ToUnity(float[] xyzw)
        {
            return ToUnity(xyzw[0], xyzw[1], xyzw[2], xyzw[3]);
        }

        /// <summary>The same rotation seen from a character that faces +Z (towards a camera looking
        /// at it along -Z), as most imported characters do: a half turn about Y conjugates it.</summary>
        public static Quaternion ForCharacterFacingPositiveZ(Quaternion unity)
        {
            return new Quaternion(-unity.x, unity.y, -unity.z, unity.w);
        }
    }
}
