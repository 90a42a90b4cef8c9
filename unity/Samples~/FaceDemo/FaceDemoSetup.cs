using System;
using System.IO;
using Byoc.Interop;
using UnityEngine;
using UnityEngine.Video;

namespace Byoc.Samples
{
    /// <summary>Builds the face demo at run time, so that the sample needs no hand-made scene:
    /// loads a character (.glb through glTFast, or a prefab), a camera looking at it, a picture
    /// source (the webcam, or a video), a FaceAnimator with the adapter and a BlendshapeDriver.
    /// Put it on an empty GameObject in an empty scene and press Play.</summary>
    public class FaceDemoSetup : MonoBehaviour
    {
        [Header("Character (one of)")]
        [Tooltip("A prefab of the character (e.g. the .glb imported by glTFast).")]
        public GameObject characterPrefab;
        [Tooltip("A .glb loaded at run time: absolute, a URL, or relative to StreamingAssets.")]
        public string characterGlb = "BYOC/Samples/astronaut_arkit52.glb";

        [Header("Adapter (one of)")]
        public ByocAdapterAsset adapter;
        [Tooltip("A .byoc file: absolute, or relative to StreamingAssets.")]
        public string adapterPath = "BYOC/Samples/astronaut_arkit52.byoc";

        [Header("Input")]
        [Tooltip("Drive the character from this video instead of the webcam.")]
        public VideoClip video;
        public bool mirrorWebcamPreview = true;

        FaceAnimator _animator;
        BlendshapeDriver _driver;
        FaceSource _source;
        string _status = "loading...";

#if UNITY_EDITOR
        // Adding the component fills in the sample's own character and adapter (Characters/).
        void Reset()
        {
            foreach (string guid in UnityEditor.AssetDatabase.FindAssets("astronaut_arkit52"))
            {
                string p = UnityEditor.AssetDatabase.GUIDToAssetPath(guid);
                if (adapter == null) adapter = UnityEditor.AssetDatabase.LoadAssetAtPath<ByocAdapterAsset>(p);
                if (characterPrefab == null && p.EndsWith(".glb", StringComparison.OrdinalIgnoreCase))
                    characterPrefab = UnityEditor.AssetDatabase.LoadAssetAtPath<GameObject>(p);
            }
        }
#endif

        async void Start()
        {
            var root = new GameObject("Character").transform;
            root.SetParent(transform, false);
            try
            {
                if (characterPrefab != null)
                {
                    Instantiate(characterPrefab, root);
                }
                else
                {
                    string uri = ToUri(characterGlb);
                    var gltf = new GLTFast.GltfImport();
                    if (!await gltf.Load(uri)) throw new Exception("glTFast could not load " + uri);
                    if (!await gltf.InstantiateMainSceneAsync(root)) throw new Exception("glTFast could not instantiate " + uri);
                }
            }
            catch (Exception e)
            {
                _status = "Character: " + e.Message;
                Debug.LogError("BYOC sample: " + e.Message, this);
                return;
            }
            if (this == null) return; // the scene was left while loading

            // Configure the components on an inactive object: FaceAnimator opens the library in
            // OnEnable, so everything must be set before it first runs.
            var rig = new GameObject("BYOC");
            rig.SetActive(false);
            rig.transform.SetParent(transform, false);

            if (video != null)
            {
                var player = rig.AddComponent<VideoPlayer>();
                player.clip = video;
                player.isLooping = true;
                player.renderMode = VideoRenderMode.APIOnly;
                player.audioOutputMode = VideoAudioOutputMode.None;
                player.playOnAwake = true;
                var vs = rig.AddComponent<VideoFaceSource>();
                vs.player = player;
                _source = vs;
            }
            else
            {
                _source = rig.AddComponent<WebCamFaceSource>();
            }

            _animator = rig.AddComponent<FaceAnimator>();
            _animator.source = _source;
            _animator.adapterAsset = adapter;
            _animator.adapterPath = adapter == null ? adapterPath : "";
            _animator.calibrateKey = KeyCode.N;

            _driver = rig.AddComponent<BlendshapeDriver>();
            _driver.faceAnimator = _animator;
            _driver.characterRoot = root;
            _driver.CollectRenderers();
            _driver.headBone = BlendshapeDriver.FindHeadBone(root);
            if (_driver.headBone == null && _driver.renderers.Count > 0) _driver.headBone = _driver.renderers[0].transform;

            FrameCamera(root);
            rig.SetActive(true);
            _status = "running";
        }

        static string ToUri(string p)
        {
            if (p.Contains("://") || Path.IsPathRooted(p)) return p;
            return Path.Combine(Application.streamingAssetsPath, p);
        }

        void FrameCamera(Transform root)
        {
            Camera cam = Camera.main;
            if (cam == null)
            {
                cam = new GameObject("Main Camera").AddComponent<Camera>();
                cam.tag = "MainCamera";
            }
            if (FindObjectOfType<Light>() == null)
            {
                var light = new GameObject("Light").AddComponent<Light>();
                light.type = LightType.Directional;
                light.transform.rotation = Quaternion.Euler(20f, 160f, 0f);
            }
            var bounds = new Bounds(root.position, Vector3.zero);
            bool any = false;
            foreach (var r in root.GetComponentsInChildren<Renderer>())
            {
                if (!any) { bounds = r.bounds; any = true; }
                else bounds.Encapsulate(r.bounds);
            }
            float size = Mathf.Max(bounds.size.x, bounds.size.y, 0.1f);
            cam.fieldOfView = 30f;
            float dist = size * 0.8f / Mathf.Tan(cam.fieldOfView * 0.5f * Mathf.Deg2Rad);
            cam.transform.position = bounds.center + root.forward * dist;
            cam.transform.rotation = Quaternion.LookRotation(-root.forward, Vector3.up);
            cam.nearClipPlane = dist * 0.05f;
            cam.farClipPlane = dist * 10f;
        }

        void OnGUI()
        {
            GUILayout.BeginArea(new Rect(10, 10, 360, 200), GUI.skin.box);
            GUILayout.Label("BYOC face demo: " + _status);
            if (_animator != null)
            {
                if (!string.IsNullOrEmpty(_animator.LastError)) GUILayout.Label("Error: " + _animator.LastError);
                GUILayout.Label(_animator.HasFace ? "face: yes (frames " + _animator.FramesProcessed + ")" : "face: looking...");
                GUILayout.Label("neutral: " + (_animator.IsCalibrated ? "calibrated" : "generic"));
                if (GUILayout.Button("Calibrate (relax, look at the camera) [N]")) _animator.Calibrate();
                if (GUILayout.Button("Forget calibration")) _animator.ClearCalibration();
            }
            GUILayout.EndArea();
            if (_source != null && _source.CurrentTexture != null)
            {
                var r = new Rect(Screen.width - 250, 10, 240, 180);
                if (mirrorWebcamPreview && video == null) r = new Rect(r.xMax, r.y, -r.width, r.height);
                GUI.DrawTexture(r, _source.CurrentTexture, ScaleMode.ScaleToFit, false);
            }
        }
    }
}
