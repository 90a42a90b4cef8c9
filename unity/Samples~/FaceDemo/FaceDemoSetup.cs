using System;
using System.IO;
using Byoc.Interop;
using UnityEngine;
using UnityEngine.Video;

namespace Byoc.Samples
{
    /// <summary>Builds the face demo at run time, so that the sample needs no hand-made scene:
    /// a character (a prefab, or a .glb through glTFast), a picture source (the webcam, or a
    /// video), a FaceAnimator with the adapter, a BlendshapeDriver and an in-world status panel.
    /// Put it on an empty GameObject and press Play. In an XR rig it leaves the headset's camera
    /// alone (its field of view and pose belong to the device), puts the character in front of
    /// it, and does not turn the character's head (BlendshapeDriver.driveHeadInXR is off). Keys
    /// (N: calibrate, M: forget) work with the Input System and the legacy Input Manager; from
    /// an XR UI, call Calibrate() / ForgetCalibration().</summary>
    public class FaceDemoSetup : MonoBehaviour
    {
        [Header("Character (one of)")]
        [Tooltip("A prefab of the character (e.g. the .glb imported by glTFast).")]
        public GameObject characterPrefab;
        [Tooltip("A .glb loaded at run time by glTFast: absolute, a URL, or relative to StreamingAssets.")]
        public string characterGlb = "BYOC/Samples/astronaut_arkit52.glb";

        [Header("Adapter (one of)")]
        public ByocAdapterAsset adapter;
        [Tooltip("A .byoc file: absolute, or relative to StreamingAssets.")]
        public string adapterPath = "BYOC/Samples/astronaut_arkit52.byoc";

        [Header("Input")]
        [Tooltip("Drive the character from this video instead of the webcam.")]
        public VideoClip video;
        public bool mirrorWebcamPreview = true;
        public KeyCode calibrateKey = KeyCode.N;
        public KeyCode forgetKey = KeyCode.M;
        [Tooltip("Press to start a head-turn take (relaxed face, turn the head slowly for a few seconds), again to finish it.")]
        public KeyCode headTurnsKey = KeyCode.H;

        [Header("XR")]
        [Tooltip("How far in front of the headset the character is put (m).")]
        public float distanceInXR = 1.2f;

        /// <summary>glTFast's packages, one of which loads .glb characters at run time.</summary>
        public const string GltfastHint = "install glTFast for .glb characters: com.unity.cloud.gltfast (Unity 2022.3+, 6.x) or com.atteneder.gltfast (5.x), or set Character Prefab";

        FaceAnimator _animator;
        BlendshapeDriver _driver;
        FaceSource _source;
        string _status = "loading...";
        TextMesh _panel;
        string _panelText;
        Material _previewMaterial;
        Transform _preview;
#if BYOC_GLTFAST
        GLTFast.GltfImport _gltf;
#endif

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
            CreatePanel();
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
#if BYOC_GLTFAST
                    string uri = ToUri(characterGlb);
                    // the import owns the meshes, materials and textures: kept until OnDestroy
                    _gltf = new GLTFast.GltfImport();
                    if (!await _gltf.Load(uri)) throw new Exception("glTFast could not load " + uri);
                    if (this == null) return; // the scene was left while loading (OnDestroy disposed it)
                    if (!await _gltf.InstantiateMainSceneAsync(root)) throw new Exception("glTFast could not instantiate " + uri);
#else
                    await System.Threading.Tasks.Task.Yield();
                    throw new Exception("no character: " + GltfastHint + ".");
#endif
                }
            }
            catch (Exception e)
            {
                _status = "Character: " + e.Message;
                Debug.LogError("BYOC sample: " + e.Message, this);
                return;
            }
            if (this == null) return; // the scene was left while loading

            // Configure the components on an inactive object: FaceAnimator starts opening the
            // library in OnEnable, so everything must be set before it first runs.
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
            _animator.calibrateKey = KeyCode.None; // read here, with the forget key

            _driver = rig.AddComponent<BlendshapeDriver>();
            _driver.faceAnimator = _animator;
            _driver.characterRoot = root;
            _driver.driveHeadInXR = false; // the headset or IK owns an avatar's head in XR
            _driver.CollectRenderers();
            _driver.headBone = BlendshapeDriver.FindHeadBone(root);
            if (_driver.headBone == null && _driver.renderers.Count > 0) _driver.headBone = _driver.renderers[0].transform;

            PlaceInView(root);
            rig.SetActive(true);
            _status = "running";
        }

        void OnDestroy()
        {
#if BYOC_GLTFAST
            if (_gltf != null) _gltf.Dispose();
            _gltf = null;
#endif
            if (_previewMaterial != null) Destroy(_previewMaterial);
        }

        static string ToUri(string p)
        {
            if (p.Contains("://") || Path.IsPathRooted(p)) return p;
            return Path.Combine(Application.streamingAssetsPath, p);
        }

        static T FindAny<T>() where T : UnityEngine.Object
        {
#if UNITY_2023_1_OR_NEWER
            return FindFirstObjectByType<T>();
#else
            return FindObjectOfType<T>();
#endif
        }

        /// <summary>Without XR: a camera framing the character's face. With XR: the character in
        /// front of the headset's camera, turned towards it; the camera is the device's.</summary>
        void PlaceInView(Transform root)
        {
            Camera cam = Camera.main;
            if (cam == null)
            {
                cam = new GameObject("Main Camera").AddComponent<Camera>();
                cam.tag = "MainCamera";
            }
            if (FindAny<Light>() == null)
            {
                var light = new GameObject("Light").AddComponent<Light>();
                light.type = LightType.Directional;
                light.transform.rotation = Quaternion.Euler(20f, 160f, 0f);
            }
            Bounds bounds = CharacterBounds(root);
            float size = Mathf.Max(bounds.size.x, bounds.size.y, 0.1f);
            if (ByocXR.DrivesCamera(cam))
            {
                Vector3 eye = cam.transform.position;
                Vector3 ahead = cam.transform.forward;
                ahead.y = 0f;
                ahead = ahead.sqrMagnitude < 1e-6f ? Vector3.forward : ahead.normalized;
                // the character faces +Z: turn it to face the viewer, face at eye height
                root.rotation = Quaternion.LookRotation(-ahead, Vector3.up);
                bounds = CharacterBounds(root);
                Vector3 target = eye + ahead * distanceInXR;
                root.position += target - new Vector3(bounds.center.x, bounds.max.y - size * 0.12f, bounds.center.z);
                PlacePanel(root, CharacterBounds(root), -ahead);
                return;
            }
            cam.fieldOfView = 30f;
            float dist = size * 0.8f / Mathf.Tan(cam.fieldOfView * 0.5f * Mathf.Deg2Rad);
            cam.transform.position = bounds.center + root.forward * dist;
            cam.transform.rotation = Quaternion.LookRotation(-root.forward, Vector3.up);
            cam.nearClipPlane = dist * 0.05f;
            cam.farClipPlane = dist * 10f;
            PlacePanel(root, bounds, root.forward);
        }

        static Bounds CharacterBounds(Transform root)
        {
            var bounds = new Bounds(root.position, Vector3.zero);
            bool any = false;
            foreach (var r in root.GetComponentsInChildren<Renderer>())
            {
                if (!any) { bounds = r.bounds; any = true; }
                else bounds.Encapsulate(r.bounds);
            }
            return bounds;
        }

        // ---- in-world status panel (a TextMesh: no IMGUI, readable in a headset) -------------

        void CreatePanel()
        {
            var go = new GameObject("BYOC Status");
            go.transform.SetParent(transform, false);
            _panel = go.AddComponent<TextMesh>();
#if UNITY_2022_2_OR_NEWER
            _panel.font = Resources.GetBuiltinResource<Font>("LegacyRuntime.ttf");
#else
            _panel.font = Resources.GetBuiltinResource<Font>("Arial.ttf");
#endif
            if (_panel.font != null) go.GetComponent<MeshRenderer>().sharedMaterial = _panel.font.material;
            _panel.fontSize = 48;
            _panel.characterSize = 0.01f;
            _panel.anchor = TextAnchor.UpperLeft;
            _panel.color = Color.white;
        }

        /// <summary>The panel beside the character, facing the viewer (towards: the direction
        /// from the character to the viewer); the picture preview under it.</summary>
        void PlacePanel(Transform root, Bounds bounds, Vector3 towards)
        {
            float size = Mathf.Max(bounds.size.x, bounds.size.y, 0.1f);
            Vector3 side = Vector3.Cross(Vector3.up, towards).normalized; // beside the character, horizontally
            Quaternion facing = Quaternion.LookRotation(-towards, Vector3.up);
            _panel.transform.SetPositionAndRotation(
                new Vector3(bounds.center.x, bounds.max.y, bounds.center.z) + side * (bounds.extents.x + size * 0.1f), facing);
            float scale = size / 0.5f;
            _panel.transform.localScale = new Vector3(scale, scale, scale);
            CreatePreview(_panel.transform.position - Vector3.up * size * 0.55f + side * size * 0.3f, facing, size * 0.6f);
        }

        void CreatePreview(Vector3 position, Quaternion rotation, float width)
        {
            Shader shader = Shader.Find("Unlit/Texture");
            if (shader == null) shader = Shader.Find("Universal Render Pipeline/Unlit");
            if (shader == null) shader = Shader.Find("Sprites/Default");
            if (shader == null) return; // no preview; the panel still shows the state
            var go = new GameObject("BYOC Picture");
            go.transform.SetParent(transform, false);
            go.transform.SetPositionAndRotation(position, rotation);
            var mesh = new Mesh { name = "BYOC preview quad" };
            mesh.vertices = new[] { new Vector3(-0.5f, -0.5f, 0f), new Vector3(0.5f, -0.5f, 0f), new Vector3(-0.5f, 0.5f, 0f), new Vector3(0.5f, 0.5f, 0f) };
            mesh.uv = new[] { new Vector2(0f, 0f), new Vector2(1f, 0f), new Vector2(0f, 1f), new Vector2(1f, 1f) };
            mesh.triangles = new[] { 0, 2, 1, 2, 3, 1, 0, 1, 2, 2, 1, 3 }; // both sides
            mesh.RecalculateBounds();
            go.AddComponent<MeshFilter>().sharedMesh = mesh;
            _previewMaterial = new Material(shader);
            go.AddComponent<MeshRenderer>().sharedMaterial = _previewMaterial;
            bool mirror = mirrorWebcamPreview && video == null;
            go.transform.localScale = new Vector3(mirror ? -width : width, width * 0.75f, 1f);
            _preview = go.transform;
        }

        void Update()
        {
            if (_animator != null)
            {
                if (ByocInput.GetKeyDown(calibrateKey)) Calibrate();
                if (ByocInput.GetKeyDown(forgetKey)) ForgetCalibration();
                if (ByocInput.GetKeyDown(headTurnsKey)) ToggleHeadTurns();
            }
            if (_preview != null && _source != null && _source.CurrentTexture != null && _previewMaterial.mainTexture != _source.CurrentTexture)
                _previewMaterial.mainTexture = _source.CurrentTexture;
            string text = PanelText();
            if (_panel != null && text != _panelText)
            {
                _panel.text = text;
                _panelText = text;
            }
        }

        /// <summary>Calibrates the neutral (relax, look at the camera): for buttons and XR UI.</summary>
        public void Calibrate()
        {
            if (_animator != null && !_animator.Calibrate())
                _status = "running (calibrate when a face is seen)";
        }

        public void ForgetCalibration()
        {
            if (_animator != null) _animator.ClearCalibration();
        }

        /// <summary>Starts a head-turn take, or finishes the one running: keep a relaxed face and
        /// turn the head slowly (left and right, up and down, a tilt) in between. For buttons and XR UI.</summary>
        public void ToggleHeadTurns()
        {
            if (_animator == null) return;
            if (_animator.IsTakingHeadTurns) _animator.FinishHeadTurnTake();
            else _animator.BeginHeadTurnTake();
        }

        string PanelText()
        {
            string s = "BYOC face demo: " + _status;
            if (_animator == null) return s;
            if (!string.IsNullOrEmpty(_animator.LastError)) s += "\nerror: " + Wrap(_animator.LastError, 48);
            if (_animator.IsOpening) s += "\nopening the base model...";
            s += "\n" + (_animator.HasFace ? "face: yes (frames " + _animator.FramesProcessed + ")" : "face: looking...");
            s += "\nneutral: " + (_animator.CalibrationPending ? "calibrating..." : _animator.IsCalibrated ? "calibrated" : "generic");
            s += "\nhead turns: " + (_animator.IsTakingHeadTurns ? "keep a relaxed face, turn your head slowly, then " + headTurnsKey + " again" : _animator.HasHeadTurns ? "taken out (" + _animator.LastHeadTurnResult.Frames + " frames)" : "not taken");
            s += "\n" + calibrateKey + ": calibrate   " + forgetKey + ": forget   " + headTurnsKey + ": head turns";
            return s;
        }

        static string Wrap(string s, int width)
        {
            var b = new System.Text.StringBuilder();
            int col = 0;
            foreach (string word in s.Split(' '))
            {
                if (col > 0 && col + word.Length > width) { b.Append('\n'); col = 0; }
                else if (col > 0) { b.Append(' '); col++; }
                b.Append(word);
                col += word.Length;
            }
            return b.ToString();
        }
    }
}
