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
    /// Threads: OnEnable opens the base model (ONNX sessions: a visible hitch in VR) on a
    /// background thread and starts driving when it is ready (IsOpening meanwhile). With
    /// processOnWorkerThread the tracker runs on one worker thread (frames are copied once into
    /// a reused buffer; the newest frame wins); Calibrate and ClearCalibration are then queued
    /// to that thread, so the main thread never waits on an inference. The handle is never used
    /// by two threads at once. Results are published to the main thread in LateUpdate.</summary>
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
        [Tooltip("Off: the library's own settings for the kind above (byoc_tracker_options_default). On: the values below.")]
        public bool customSmoothing = false;
        // Filled from the library when the component is added (Reset), so that the Inspector
        // shows its defaults; used only with customSmoothing.
        [Tooltip("One Euro: cutoff frequency at rest (Hz); lower is smoother.")]
        public float minCutoff;
        [Tooltip("One Euro: how fast the cutoff rises with speed; higher is snappier.")]
        public float beta;
        public float derivativeCutoff;
        public float headMinCutoff;
        public float headBeta;
        [Tooltip("EMA: weight of the previous value for expressions (the paper's 0.6).")]
        [Range(0f, 0.99f)] public float emaExpression;
        [Tooltip("EMA: weight of the previous value for the head (the paper's 0.8).")]
        [Range(0f, 0.99f)] public float emaHead;

        [Header("Neutral")]
        [Tooltip("Calibrated neutral faces are saved per user id under persistentDataPath/BYOC.")]
        public string userId = "default";
        public bool persistNeutral = true;
        [Tooltip("A performer's range (BeginRangeTake / CaptureRange / FinishRangeTake) is saved per user id and adapter under persistentDataPath/BYOC, and loaded when the animator opens.")]
        public bool persistRange = true;
        [Tooltip("A performer's head-turn calibration (BeginHeadTurnTake / FinishHeadTurnTake) is saved per user id under persistentDataPath/BYOC, and loaded when the animator opens.")]
        public bool persistHeadTurns = true;
        [Tooltip("Key that calibrates the neutral (None: call Calibrate() from your UI). Read through the Input System or the legacy Input Manager, whichever is active.")]
        public KeyCode calibrateKey = KeyCode.None;
        [Tooltip("Open the base model on a background thread (no main-thread hitch); off: in OnEnable.")]
        public bool openInBackground = true;

        /// <summary>Raised on the main thread after new results were published (in LateUpdate,
        /// after animation, so drivers win over an Animator).</summary>
        public event Action<FaceAnimator> Updated;

        /// <summary>Raised on the main thread when a calibration finished (true) or failed (false).</summary>
        public event Action<FaceAnimator, bool> CalibrationFinished;
        /// <summary>A range step (BeginRangeTake, CaptureRange, FinishRangeTake, ClearRange) ran on the
        /// tracker's thread: its name and the error message, or null when it worked.</summary>
        public event Action<FaceAnimator, string, string> RangeStepFinished;
        /// <summary>A head-turn step (BeginHeadTurnTake, FinishHeadTurnTake, ClearHeadTurns) ran on the
        /// tracker's thread: its name and the error message, or null when it worked.
        /// LastHeadTurnResult tells what a finished take was fitted from.</summary>
        public event Action<FaceAnimator, string, string> HeadTurnStepFinished;

        // results (main thread)
        public bool IsRunning { get { return _tracker != null; } }
        /// <summary>True while the base model is being opened in the background.</summary>
        public bool IsOpening { get { return _opening != null; } }
        /// <summary>True from Calibrate() until the worker thread has calibrated.</summary>
        public bool CalibrationPending { get; private set; }
        public bool HasFace { get; private set; }
        public ByocFace LastFace { get; private set; }
        public string[] BlendshapeNames { get; private set; }
        /// <summary>Coefficients of the last face (adapter output order), reused between frames.</summary>
        public float[] Coefficients { get; private set; }
        /// <summary>Head rotation in Unity's convention (the library's x, y, z, w as -x, -y, z, w).</summary>
        public Quaternion HeadRotation { get; private set; }
        public bool IsCalibrated { get; private set; }
        /// <summary>Coefficients go through the performer's range.</summary>
        public bool HasRange { get; private set; }
        /// <summary>From BeginRangeTake until FinishRangeTake (or a failed begin).</summary>
        public bool IsTakingRange { get; private set; }
        /// <summary>What a turn of the head shows of the performer's relaxed face is taken out of every frame.</summary>
        public bool HasHeadTurns { get; private set; }
        /// <summary>From BeginHeadTurnTake until FinishHeadTurnTake worked (or ClearHeadTurns).</summary>
        public bool IsTakingHeadTurns { get; private set; }
        /// <summary>The last finished head-turn take's faces and spread of angles.</summary>
        public HeadTurnResult LastHeadTurnResult { get; private set; }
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
        // queued for the worker: 0 none, 1 calibrate, 2 reset (the last request wins)
        int _request;
        // range and head-turn steps queued for the tracker's thread, run in order (under _gate)
        readonly System.Collections.Generic.List<Action> _jobs = new System.Collections.Generic.List<Action>();
        // their results for the main thread (under _resultLock)
        readonly System.Collections.Generic.List<StepResult> _stepResults = new System.Collections.Generic.List<StepResult>();
        string _rangePath, _headTurnsPath;
        bool _calibrationDone;
        string _calibrationError;
        OpenJob _opening;

        public ByocTrackerOptions BuildOptions()
        {
            var o = Tracker.DefaultOptions();
            o.Threads = (uint)Mathf.Clamp(threads, 1, 64);
            o.Still = stillImages ? 1u : 0u;
            o.Smoothing.Kind = smoothing;
            if (customSmoothing)
            {
                o.Smoothing.MinCutoff = minCutoff;
                o.Smoothing.Beta = beta;
                o.Smoothing.DCutoff = derivativeCutoff;
                o.Smoothing.HeadMinCutoff = headMinCutoff;
                o.Smoothing.HeadBeta = headBeta;
                o.Smoothing.EmaExpression = emaExpression;
                o.Smoothing.EmaHead = emaHead;
            }
            return o;
        }

        // Unity calls this when the component is added or reset: the smoothing fields show the
        // library's defaults (left as they are when the library cannot load yet).
        void Reset()
        {
            try
            {
                var d = Tracker.DefaultOptions().Smoothing;
                minCutoff = d.MinCutoff;
                beta = d.Beta;
                derivativeCutoff = d.DCutoff;
                headMinCutoff = d.HeadMinCutoff;
                headBeta = d.HeadBeta;
                emaExpression = d.EmaExpression;
                emaHead = d.EmaHead;
            }
            catch (Exception e)
            {
                Debug.LogWarning("BYOC: smoothing defaults not read from the native library (" + e.Message + ")");
            }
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
            OpenJob job;
            try
            {
                Close();
                job = PrepareOpen();
            }
            catch (Exception e)
            {
                Fail(e);
                yield break;
            }
            if (openInBackground && Application.platform != RuntimePlatform.WebGLPlayer)
            {
                _opening = job;
                var t = new Thread(job.Run) { IsBackground = true, Name = "BYOC open" };
                t.Start();
                while (!job.Done) yield return null;
                _opening = null;
            }
            else
            {
                job.Run();
            }
            if (!isActiveAndEnabled)
            {
                job.Abandon();
                yield break;
            }
            if (job.Error != null)
            {
                Fail(job.Error);
                yield break;
            }
            Finish(job);
        }

        void Fail(Exception e)
        {
            LastError = e.Message;
            Debug.LogError("BYOC: " + e.Message, this);
            Close();
        }

        /// <summary>Opens the tracker and the adapter on the calling thread (OnEnable does it in
        /// the background; call this after changing settings).</summary>
        public void Open()
        {
            Close();
            OpenJob job = PrepareOpen();
            job.Run();
            if (job.Error != null) throw job.Error;
            Finish(job);
        }

        /// <summary>Everything that needs the main thread (Application paths, the adapter asset's
        /// file), gathered for the opening thread.</summary>
        OpenJob PrepareOpen()
        {
            return new OpenJob
            {
                AdapterFile = AdapterFile(),
                ModelsDir = ByocModels.Resolve(modelsFolder),
                OrtLibrary = ByocPlugins.OnnxRuntimePath(),
                Options = BuildOptions(),
                NeutralPath = NeutralStore.PathFor(userId),
                PersistNeutral = persistNeutral,
                RangeFolder = System.IO.Path.GetDirectoryName(NeutralStore.PathFor(userId)),
                UserId = userId,
                PersistRange = persistRange,
                PersistHeadTurns = persistHeadTurns,
            };
        }

        /// <summary>Takes over what the opening thread made (main thread).</summary>
        void Finish(OpenJob job)
        {
            _adapter = job.Adapter;
            _tracker = job.Tracker;
            BlendshapeNames = _adapter.Names;
            Coefficients = new float[BlendshapeNames.Length];
            _resultCoefs = new float[BlendshapeNames.Length];
            HeadRotation = Quaternion.identity;
            _lastTime = double.NegativeInfinity;
            _neutralPath = job.NeutralPath;
            IsCalibrated = job.NeutralRestored;
            if (job.NeutralWarning != null) Debug.LogWarning("BYOC: " + job.NeutralWarning, this);
            _rangePath = job.RangePath;
            HasRange = job.RangeRestored;
            IsTakingRange = false;
            _headTurnsPath = job.HeadTurnsPath;
            HasHeadTurns = job.HeadTurnsRestored;
            IsTakingHeadTurns = false;
            if (job.RangeWarning != null) Debug.LogWarning("BYOC: " + job.RangeWarning, this);
            if (job.HeadTurnsWarning != null) Debug.LogWarning("BYOC: " + job.HeadTurnsWarning, this);
            if (processOnWorkerThread && Application.platform != RuntimePlatform.WebGLPlayer)
            {
                _stop = false;
                _request = 0;
                _signal = new AutoResetEvent(false);
                _worker = new Thread(WorkerLoop) { IsBackground = true, Name = "BYOC tracker" };
                _worker.Start();
            }
            if (source != null) source.FrameReady += OnFrame;
            LastError = null;
        }

        /// <summary>The .byoc file to load (an adapter asset is written to a file first).</summary>
        string AdapterFile()
        {
            if (adapterAsset != null) return adapterAsset.MaterializePath();
            if (string.IsNullOrEmpty(adapterPath))
                throw new InvalidOperationException("FaceAnimator " + name + " has no adapter: set adapterAsset or adapterPath.");
            return System.IO.Path.IsPathRooted(adapterPath) ? adapterPath : System.IO.Path.Combine(Application.streamingAssetsPath, adapterPath);
        }

        /// <summary>Opening the base model, the adapter and the saved neutral: the slow part
        /// (ONNX Runtime sessions), run off the main thread. Whoever finishes last, the job or
        /// an abandoning component, frees the handles.</summary>
        sealed class OpenJob
        {
            public string AdapterFile, ModelsDir, OrtLibrary, NeutralPath, RangeFolder, UserId, RangePath, HeadTurnsPath;
            public ByocTrackerOptions Options;
            public bool PersistNeutral, PersistRange, RangeRestored, PersistHeadTurns, HeadTurnsRestored;
            public string RangeWarning, HeadTurnsWarning;
            public Tracker Tracker;
            public Adapter Adapter;
            public bool NeutralRestored;
            public string NeutralWarning;
            public Exception Error;
            readonly object _lock = new object();
            bool _done, _abandoned;

            public bool Done { get { lock (_lock) return _done; } }

            /// <summary>Loads a saved file into the tracker when there is one: true when it
            /// took; a file the plugin refuses is left alone and becomes a warning.</summary>
            static bool Restore(string path, Action<string> load, string what, out string warning)
            {
                warning = null;
                if (path == null || !System.IO.File.Exists(path)) return false;
                try
                {
                    load(path);
                    return true;
                }
                catch (ByocException e)
                {
                    warning = "ignoring the saved " + what + " " + path + ": " + e.NativeMessage;
                    return false;
                }
            }

            public void Run()
            {
                Adapter a = null;
                Tracker t = null;
                try
                {
                    a = Interop.Adapter.Load(AdapterFile);
                    t = Interop.Tracker.Open(ModelsDir, OrtLibrary, Options);
                    t.SetAdapter(a);
                    float[] saved = PersistNeutral ? NeutralStore.Load(NeutralPath) : null;
                    if (saved != null)
                    {
                        try
                        {
                            t.SetNeutral(saved);
                            NeutralRestored = true;
                        }
                        catch (ByocException e)
                        {
                            NeutralWarning = "ignoring the saved neutral " + NeutralPath + ": " + e.NativeMessage;
                        }
                    }
                    if (RangeFolder != null) RangePath = RangeStore.PathFor(RangeFolder, UserId, a.Names);
                    RangeRestored = PersistRange && Restore(RangePath, t.LoadRange, "range", out RangeWarning);
                    // after the neutral: the file holds the face at rest, read against it
                    if (RangeFolder != null) HeadTurnsPath = RangeStore.HeadTurnsPathFor(RangeFolder, UserId);
                    HeadTurnsRestored = PersistHeadTurns && Restore(HeadTurnsPath, t.LoadHeadTurns, "head turns", out HeadTurnsWarning);
                }
                catch (Exception e)
                {
                    Error = e;
                }
                lock (_lock)
                {
                    _done = true;
                    if (Error != null || _abandoned)
                    {
                        if (t != null) t.Dispose();
                        if (a != null) a.Dispose();
                        t = null;
                        a = null;
                    }
                    Tracker = t;
                    Adapter = a;
                }
            }

            /// <summary>The component was disabled while opening: nobody takes the handles.</summary>
            public void Abandon()
            {
                lock (_lock)
                {
                    _abandoned = true;
                    if (!_done) return;
                    if (Tracker != null) Tracker.Dispose();
                    if (Adapter != null) Adapter.Dispose();
                    Tracker = null;
                    Adapter = null;
                }
            }
        }

        /// <summary>Stops the worker and frees every native handle (OnDisable / OnDestroy do it).</summary>
        public void Close()
        {
            if (_opening != null)
            {
                _opening.Abandon();
                _opening = null;
            }
            if (source != null) source.FrameReady -= OnFrame;
            lock (_gate) _jobs.Clear();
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
            CalibrationPending = false;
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
                int request = Interlocked.Exchange(ref _request, 0);
                if (request == 1) CalibrateOnWorker();
                else if (request == 2) ResetOnWorker();
                RunJobs();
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
            if (calibrateKey != KeyCode.None && ByocInput.GetKeyDown(calibrateKey)) Calibrate();
        }

        void LateUpdate()
        {
            bool fresh = false;
            bool calibrationFinished = false;
            string calibrationError = null;
            lock (_resultLock)
            {
                if (_resultError != null)
                {
                    LastError = _resultError;
                    Debug.LogWarning("BYOC: " + _resultError, this);
                    _resultError = null;
                }
                if (_calibrationDone)
                {
                    _calibrationDone = false;
                    calibrationFinished = true;
                    calibrationError = _calibrationError;
                    _calibrationError = null;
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
            if (calibrationFinished) EndCalibration(calibrationError);
            StepResult[] stepResults = null;
            lock (_resultLock)
            {
                if (_stepResults.Count > 0)
                {
                    stepResults = _stepResults.ToArray();
                    _stepResults.Clear();
                }
            }
            if (stepResults != null) foreach (var r in stepResults) EndStep(r);
            if (!fresh) return;
            HasFace = LastFace.HasFace;
            if (HasFace) HeadRotation = HeadPose.ToUnity(LastFace);
            var handler = Updated;
            if (handler != null) handler(this);
        }

        /// <summary>Makes the current face the neutral (ask the user to relax and look at the
        /// camera first) and saves it for this user. With the worker thread the calibration is
        /// queued to it (CalibrationPending until done; CalibrationFinished tells the outcome) and
        /// this returns at once; without it, it runs now. False when not running or no face was
        /// seen yet.</summary>
        public bool Calibrate()
        {
            if (_tracker == null) return false;
            if (_worker != null)
            {
                if (!HasFace) return false;
                CalibrationPending = true;
                Interlocked.Exchange(ref _request, 1);
                _signal.Set();
                return true;
            }
            string error = CalibrateNow();
            EndCalibration(error);
            return error == null;
        }

        /// <summary>Calibrates and saves the neutral on the thread that owns the tracker; the
        /// error message, or null.</summary>
        string CalibrateNow()
        {
            var neutral = new float[ByocNative.NeutralLength];
            try
            {
                lock (_trackerLock)
                {
                    if (_tracker == null) return "the tracker was closed";
                    _tracker.Calibrate();
                    _tracker.GetNeutral(neutral);
                }
            }
            catch (ByocException e)
            {
                return e.NativeMessage;
            }
            if (persistNeutral && _neutralPath != null)
            {
                try { NeutralStore.Save(_neutralPath, neutral); }
                catch (Exception e) { lock (_resultLock) _resultError = "could not save the neutral: " + e.Message; }
            }
            return null;
        }

        void CalibrateOnWorker()
        {
            string error = CalibrateNow();
            lock (_resultLock)
            {
                _calibrationDone = true;
                _calibrationError = error;
            }
        }

        void ResetOnWorker()
        {
            try
            {
                lock (_trackerLock)
                {
                    if (_tracker != null) _tracker.Reset();
                }
            }
            catch (ByocException e)
            {
                lock (_resultLock) _resultError = e.NativeMessage;
            }
        }

        void EndCalibration(string error)
        {
            CalibrationPending = false;
            if (error != null)
            {
                LastError = error;
                Debug.LogWarning("BYOC: calibration failed: " + error, this);
            }
            else
            {
                IsCalibrated = true;
            }
            var handler = CalibrationFinished;
            if (handler != null) handler(this, error == null);
        }

        // ---- a performer's range ----------------------------------------------------------

        /// <summary>Starts a calibration take of the performer's range (Tracker.RangeExpressions lists
        /// what to ask for). Then, while the performer holds each pose, CaptureRange: null for the
        /// relaxed face, else an expression name; end with FinishRangeTake. Each step runs on the
        /// tracker's thread, on the newest frame it has read (RangeStepFinished tells the outcome).
        /// Calibrate the neutral first: a capture needs a frame read after it.</summary>
        public bool BeginRangeTake()
        {
            IsTakingRange = _tracker != null;
            return RunStep("begin", false, (t, r) => t.BeginRange());
        }

        /// <summary>Adds the newest frame to the take: expression null for the relaxed face, else an
        /// expression name made at weight in (0, 1] (1: as far as the performer can).</summary>
        public bool CaptureRange(string expression, float weight = 1f)
        {
            return RunStep(expression == null ? "neutral" : expression, false, (t, r) => t.CaptureRange(expression, weight));
        }

        /// <summary>Ends the take: coefficients go through the range from then on, and it is saved
        /// for this user and adapter (persistRange).</summary>
        public bool FinishRangeTake()
        {
            return RunStep("finish", false, (t, r) =>
            {
                int unread = t.FinishRange();
                if (unread > 0) Debug.LogWarning("BYOC: " + unread + " blendshape(s) the take's expressions name barely moved; they keep their default range.");
                if (persistRange && _rangePath != null)
                {
                    System.IO.Directory.CreateDirectory(System.IO.Path.GetDirectoryName(_rangePath));
                    t.SaveRange(_rangePath);
                }
            });
        }

        /// <summary>Coefficients as the adapter gives them again; forgets the saved range.</summary>
        public bool ClearRange()
        {
            return RunStep("clear", false, (t, r) =>
            {
                t.LoadRange(null);
                if (_rangePath != null && System.IO.File.Exists(_rangePath)) System.IO.File.Delete(_rangePath);
            });
        }

        // ---- the performer's head turns -----------------------------------------------------

        /// <summary>Starts a head-turn take: ask the performer to hold a relaxed face and turn their
        /// head slowly (left and right, up and down, a tilt) for a few seconds, then call
        /// FinishHeadTurnTake. Every face read meanwhile is kept (Tracker.HeadTurnFrames counts them).
        /// Best done before a range take, which is read through it. Saved per user (persistHeadTurns)
        /// and restored when the animator opens; a new neutral moves it along.</summary>
        public bool BeginHeadTurnTake()
        {
            IsTakingHeadTurns = _tracker != null;
            return RunStep("begin", true, (t, r) => t.BeginHeadTurns());
        }

        /// <summary>Ends the take (it needs at least 8 faces; a refused take goes on): what the turns
        /// showed of the relaxed face is taken out of every frame from then on.</summary>
        public bool FinishHeadTurnTake()
        {
            return RunStep("finish", true, (t, r) =>
            {
                r.Fitted = t.FinishHeadTurns();
                if (persistHeadTurns && _headTurnsPath != null)
                {
                    System.IO.Directory.CreateDirectory(System.IO.Path.GetDirectoryName(_headTurnsPath));
                    t.SaveHeadTurns(_headTurnsPath);
                }
            });
        }

        /// <summary>Drops the head-turn calibration and a take in progress; forgets the saved one.</summary>
        public bool ClearHeadTurns()
        {
            return RunStep("clear", true, (t, r) =>
            {
                t.ClearHeadTurns();
                if (_headTurnsPath != null && System.IO.File.Exists(_headTurnsPath)) System.IO.File.Delete(_headTurnsPath);
            });
        }

        /// <summary>Runs a range (headTurns false) or head-turn step on the thread that owns the
        /// tracker (queued to the worker, or now); false when not running.</summary>
        bool RunStep(string step, bool headTurns, Action<Tracker, StepResult> op)
        {
            if (_tracker == null) return false;
            Action job = () =>
            {
                var r = new StepResult { Step = step, HeadTurns = headTurns };
                lock (_trackerLock)
                {
                    try
                    {
                        if (_tracker == null) r.Error = "the tracker was closed";
                        else op(_tracker, r);
                    }
                    catch (ByocException e) { r.Error = e.NativeMessage; }
                    catch (System.IO.IOException e) { r.Error = e.Message; }
                    catch (UnauthorizedAccessException e) { r.Error = e.Message; }
                    // the state after the step, whether it worked or not: a refused finish
                    // keeps its take, and a failed step leaves the range or calibration in use
                    if (_tracker != null)
                    {
                        try
                        {
                            r.HasRange = _tracker.HasRange;
                            r.Taking = _tracker.IsTakingRange;
                            r.HasHeadTurns = _tracker.HasHeadTurns;
                            r.TakingHeadTurns = _tracker.IsTakingHeadTurns;
                        }
                        catch (ByocException e) { if (r.Error == null) r.Error = e.NativeMessage; }
                    }
                }
                lock (_resultLock) _stepResults.Add(r);
            };
            if (_worker != null)
            {
                lock (_gate) _jobs.Add(job);
                _signal.Set();
            }
            else
            {
                job();
            }
            return true;
        }

        void RunJobs()
        {
            Action[] jobs;
            lock (_gate)
            {
                if (_jobs.Count == 0) return;
                jobs = _jobs.ToArray();
                _jobs.Clear();
            }
            foreach (var j in jobs) j();
        }

        /// <summary>What a range or head-turn step left, for the main thread.</summary>
        sealed class StepResult
        {
            public string Step, Error;
            public bool HeadTurns;
            public bool HasRange, Taking, HasHeadTurns, TakingHeadTurns;
            public HeadTurnResult Fitted;
        }

        void EndStep(StepResult r)
        {
            HasRange = r.HasRange;
            IsTakingRange = r.Taking;
            HasHeadTurns = r.HasHeadTurns;
            IsTakingHeadTurns = r.TakingHeadTurns;
            if (r.HeadTurns && r.Step == "finish" && r.Error == null) LastHeadTurnResult = r.Fitted;
            string what = r.HeadTurns ? "head-turn " : "range ";
            if (r.Error != null)
            {
                LastError = r.Error;
                Debug.LogWarning("BYOC: " + what + r.Step + " failed: " + r.Error, this);
            }
            var handler = r.HeadTurns ? HeadTurnStepFinished : RangeStepFinished;
            if (handler != null) handler(this, r.Step, r.Error);
        }

        /// <summary>Back to the generic neutral; forgets the saved one (queued to the worker
        /// thread when there is one).</summary>
        public void ClearCalibration()
        {
            if (_tracker != null)
            {
                if (_worker != null)
                {
                    Interlocked.Exchange(ref _request, 2);
                    _signal.Set();
                }
                else
                {
                    ResetOnWorker();
                }
            }
            IsCalibrated = false;
            CalibrationPending = false;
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
