using System;
using System.Collections.Generic;
using Unity.Collections;
using UnityEditor;
using UnityEditor.SceneManagement;
using UnityEngine;
using UnityEngine.SceneManagement;
using Object = UnityEngine.Object;

namespace Byoc.EditorTools
{
    /// <summary>Where the face of a character is: the bounds of the vertices its blendshapes move
    /// (shapes that move more than half of a mesh, like body morphs, are left out).</summary>
    public static class CharacterFraming
    {
        public static Bounds FaceBounds(IList<SkinnedMeshRenderer> renderers)
        {
            bool any = false;
            var bounds = new Bounds();
            foreach (var r in renderers)
            {
                Mesh mesh = r != null ? r.sharedMesh : null;
                if (mesh == null || mesh.blendShapeCount == 0) continue;
                int n = mesh.vertexCount;
                var moved = new bool[n];
                var deltas = new Vector3[n];
                var shapeMoved = new bool[n];
                for (int s = 0; s < mesh.blendShapeCount; s++)
                {
                    int frames = mesh.GetBlendShapeFrameCount(s);
                    if (frames == 0) continue;
                    mesh.GetBlendShapeFrameVertices(s, frames - 1, deltas, null, null);
                    int count = 0;
                    for (int v = 0; v < n; v++)
                    {
                        shapeMoved[v] = deltas[v].sqrMagnitude > 1e-12f;
                        if (shapeMoved[v]) count++;
                    }
                    if (count == 0 || count > n / 2) continue;
                    for (int v = 0; v < n; v++) if (shapeMoved[v]) moved[v] = true;
                }
                var baked = new Mesh();
                r.BakeMesh(baked);
                Vector3[] verts = baked.vertices;
                Object.DestroyImmediate(baked);
                Transform t = r.transform;
                for (int v = 0; v < n && v < verts.Length; v++)
                {
                    if (!moved[v]) continue;
                    Vector3 w = t.position + t.rotation * verts[v];
                    if (!any) { bounds = new Bounds(w, Vector3.zero); any = true; }
                    else bounds.Encapsulate(w);
                }
            }
            if (!any)
            {
                // no usable blendshapes: the top of the renderers' bounds
                foreach (var r in renderers)
                {
                    if (r == null) continue;
                    if (!any) { bounds = r.bounds; any = true; }
                    else bounds.Encapsulate(r.bounds);
                }
                Vector3 size = bounds.size;
                float h = size.y * 0.15f;
                bounds = new Bounds(new Vector3(bounds.center.x, bounds.max.y - h * 0.5f, bounds.center.z), new Vector3(Mathf.Min(size.x, h), h, Mathf.Min(size.z, h)));
            }
            return bounds;
        }

        /// <summary>Puts the camera straight in front of the face (the root's forward is the face's),
        /// far enough that the face fills 1/margin of the picture.</summary>
        public static void PlaceCamera(Camera camera, Bounds face, Transform root, float margin)
        {
            Vector3 forward = root.forward;
            Vector3 size = face.size;
            float radius = Mathf.Max(size.x, size.y) * 0.5f * Mathf.Max(1f, margin);
            float half = camera.fieldOfView * 0.5f * Mathf.Deg2Rad;
            float dist = radius / Mathf.Tan(half) + size.z * 0.5f;
            camera.transform.position = face.center + forward * dist;
            camera.transform.rotation = Quaternion.LookRotation(-forward, root.up);
            camera.nearClipPlane = Mathf.Max(0.001f, dist * 0.05f);
            camera.farClipPlane = dist * 20f;
        }
    }

    /// <summary>A copy of a character in its own preview scene with a camera and a light, rendered
    /// offscreen. Skinned meshes are baked (BakeMesh) into plain meshes before each render so that
    /// new blendshape weights and bone rotations show at once, outside the player loop. Used by
    /// the training wizard (renders of random expressions) and the toolkit's character preview.</summary>
    public sealed class CharacterStage : IDisposable
    {
        Scene _scene;
        GameObject _instance;
        Camera _camera;
        RenderTexture _target;
        Texture2D _cpu;
        readonly List<SkinnedMeshRenderer> _skinned = new List<SkinnedMeshRenderer>();
        readonly List<MeshFilter> _proxies = new List<MeshFilter>();
        readonly List<Object> _owned = new List<Object>();

        public BlendshapeDriver Driver { get; private set; }
        public Camera Camera { get { return _camera; } }
        public RenderTexture Target { get { return _target; } }
        public int Width { get { return _target.width; } }
        public int Height { get { return _target.height; } }
        /// <summary>Every blendshape name of the character's meshes, each once, in mesh order.</summary>
        public string[] MeshBlendshapeNames { get; private set; }

        /// <summary>sourceNames null: bind the character's own names (exact matches only).</summary>
        public CharacterStage(GameObject character, int width, int height, float margin, string[] sourceNames, float fuzzyThreshold)
        {
            if (character == null) throw new ArgumentNullException("character");
            _scene = EditorSceneManager.NewPreviewScene();
            _instance = Object.Instantiate(character);
            _instance.name = character.name;
            _instance.hideFlags = HideFlags.HideAndDontSave;
            SceneManager.MoveGameObjectToScene(_instance, _scene);
            foreach (var r in _instance.GetComponentsInChildren<SkinnedMeshRenderer>(true))
            {
                if (r.sharedMesh == null) continue;
                _skinned.Add(r);
                var go = new GameObject(r.name + " (baked)");
                go.hideFlags = HideFlags.HideAndDontSave;
                SceneManager.MoveGameObjectToScene(go, _scene);
                var mf = go.AddComponent<MeshFilter>();
                var mesh = new Mesh { name = r.sharedMesh.name + " (baked)" };
                mesh.MarkDynamic();
                _owned.Add(mesh);
                mf.sharedMesh = mesh;
                var mr = go.AddComponent<MeshRenderer>();
                mr.sharedMaterials = r.sharedMaterials;
                _proxies.Add(mf);
                _owned.Add(go);
                r.enabled = false;
            }
            var names = new List<string>();
            var seen = new HashSet<string>();
            var withShapes = new List<SkinnedMeshRenderer>();
            foreach (var r in _skinned)
            {
                if (r.sharedMesh.blendShapeCount == 0) continue;
                withShapes.Add(r);
                for (int i = 0; i < r.sharedMesh.blendShapeCount; i++)
                {
                    string n = r.sharedMesh.GetBlendShapeName(i);
                    if (seen.Add(n)) names.Add(n);
                }
            }
            MeshBlendshapeNames = names.ToArray();

            Driver = _instance.GetComponentInChildren<BlendshapeDriver>(true);
            if (Driver == null) Driver = _instance.AddComponent<BlendshapeDriver>();
            if (Driver.renderers.Count == 0) Driver.renderers.AddRange(withShapes);
            if (Driver.characterRoot == null) Driver.characterRoot = _instance.transform;
            if (Driver.headBone == null) Driver.headBone = BlendshapeDriver.FindHeadBone(_instance.transform);
            // a character without bones (a face mesh): turn the face itself
            if (Driver.headBone == null && withShapes.Count > 0 && withShapes[0].bones.Length == 0) Driver.headBone = withShapes[0].transform;
            Driver.faceAnimator = null;
            if (sourceNames == null)
            {
                Driver.fuzzyThreshold = 1f;
                Driver.overrides.Clear();
                sourceNames = MeshBlendshapeNames;
            }
            else
            {
                Driver.fuzzyThreshold = fuzzyThreshold;
            }
            if (sourceNames.Length > 0) Driver.Bind(sourceNames);
            foreach (var a in _instance.GetComponentsInChildren<Animator>(true)) a.enabled = false;

            var camGo = new GameObject("BYOC camera");
            camGo.hideFlags = HideFlags.HideAndDontSave;
            SceneManager.MoveGameObjectToScene(camGo, _scene);
            _owned.Add(camGo);
            _camera = camGo.AddComponent<Camera>();
            _camera.enabled = false;
            _camera.scene = _scene;
            _camera.cameraType = CameraType.Preview;
            _camera.clearFlags = CameraClearFlags.SolidColor;
            _camera.backgroundColor = new Color(0.45f, 0.45f, 0.45f, 1f);
            _camera.fieldOfView = 20f;
            _target = new RenderTexture(width, height, 24, RenderTextureFormat.ARGB32);
            _target.antiAliasing = 4;
            _target.Create();
            _owned.Add(_target);
            _camera.targetTexture = _target;
            _cpu = new Texture2D(width, height, TextureFormat.RGBA32, false);
            _owned.Add(_cpu);

            Bake();
            Bounds face = CharacterFraming.FaceBounds(withShapes.Count > 0 ? withShapes : _skinned);
            CharacterFraming.PlaceCamera(_camera, face, _instance.transform, margin);

            var lightGo = new GameObject("BYOC light");
            lightGo.hideFlags = HideFlags.HideAndDontSave;
            SceneManager.MoveGameObjectToScene(lightGo, _scene);
            _owned.Add(lightGo);
            var light = lightGo.AddComponent<Light>();
            light.type = LightType.Directional;
            light.intensity = 1.1f;
            light.shadows = LightShadows.None;
            lightGo.transform.rotation = Quaternion.LookRotation(-_instance.transform.forward + Vector3.down * 0.35f + _instance.transform.right * 0.2f);
        }

        /// <summary>Sets the expression (coefficients in the bound source order).</summary>
        public void SetCoefficients(float[] coefficients)
        {
            if (Driver.IsBound) Driver.Apply(coefficients);
        }

        void Bake()
        {
            for (int i = 0; i < _skinned.Count; i++)
            {
                var r = _skinned[i];
                r.BakeMesh(_proxies[i].sharedMesh);
                _proxies[i].transform.SetPositionAndRotation(r.transform.position, r.transform.rotation);
            }
        }

        /// <summary>What byoc_dataset_set_mesh takes (DatasetBuilder.SetMesh, bottom-up): each
        /// vertex of the meshes with blendshapes that the camera sees in the picture at rest,
        /// where it is on screen (pixels from the bottom-left, distance from the camera) and in
        /// the world, and its motion under each blendshape of MeshBlendshapeNames at full weight,
        /// measured by baking the character as the renders do (so skinning and the driver's
        /// weights are those of the samples). Vertices outside the picture (the body below the
        /// face) cannot lie under a landmark and are left out. Leaves the character at rest.</summary>
        public void MeshUnderCamera(out float[] screen, out float[] rest, out float[] deltas)
        {
            int k = MeshBlendshapeNames.Length;
            var weights = new float[k];
            SetCoefficients(weights);
            Bake();
            Vector3[] all = FaceVertices();
            var kept = new List<int>();
            var onScreen = new List<Vector3>();
            for (int i = 0; i < all.Length; i++)
            {
                Vector3 p = _camera.WorldToScreenPoint(all[i]);
                if (p.z <= 0f || p.x < 0f || p.y < 0f || p.x > Width || p.y > Height) continue;
                kept.Add(i);
                onScreen.Add(p);
            }
            int v = kept.Count;
            screen = new float[3 * v];
            rest = new float[3 * v];
            for (int i = 0; i < v; i++)
            {
                Vector3 p = onScreen[i], w = all[kept[i]];
                screen[3 * i] = p.x; screen[3 * i + 1] = p.y; screen[3 * i + 2] = p.z;
                rest[3 * i] = w.x; rest[3 * i + 1] = w.y; rest[3 * i + 2] = w.z;
            }
            deltas = new float[3 * v * k];
            for (int j = 0; j < k; j++)
            {
                weights[j] = 1f;
                SetCoefficients(weights);
                Bake();
                Vector3[] moved = FaceVertices();
                weights[j] = 0f;
                for (int i = 0; i < v; i++)
                {
                    Vector3 m = moved[kept[i]], w = all[kept[i]];
                    int o = 3 * (j * v + i);
                    deltas[o] = m.x - w.x; deltas[o + 1] = m.y - w.y; deltas[o + 2] = m.z - w.z;
                }
            }
            SetCoefficients(weights);
            Bake();
        }

        /// <summary>The baked vertices of the meshes with blendshapes, in world space, one mesh
        /// after another.</summary>
        Vector3[] FaceVertices()
        {
            var all = new List<Vector3>();
            for (int i = 0; i < _skinned.Count; i++)
            {
                if (_skinned[i].sharedMesh.blendShapeCount == 0) continue;
                Transform t = _proxies[i].transform;
                foreach (Vector3 p in _proxies[i].sharedMesh.vertices) all.Add(t.position + t.rotation * p);
            }
            return all.ToArray();
        }

        /// <summary>Renders the current pose into Target.</summary>
        public void Render()
        {
            Bake();
            _camera.Render();
        }

        /// <summary>Renders and reads the picture back: RGBA32, bottom row first, valid until the
        /// next call.</summary>
        public NativeArray<byte> RenderAndRead()
        {
            Render();
            var prev = RenderTexture.active;
            RenderTexture.active = _target;
            _cpu.ReadPixels(new Rect(0, 0, _target.width, _target.height), 0, 0, false);
            RenderTexture.active = prev;
            return _cpu.GetRawTextureData<byte>();
        }

        /// <summary>The last picture read (applied to the GPU for display).</summary>
        public Texture2D LastPicture()
        {
            _cpu.Apply(false);
            return _cpu;
        }

        public void Dispose()
        {
            if (Driver != null) Driver.Unbind();
            Driver = null;
            if (_camera != null) _camera.targetTexture = null;
            if (_target != null) _target.Release();
            foreach (var o in _owned) if (o != null) Object.DestroyImmediate(o);
            _owned.Clear();
            if (_instance != null) Object.DestroyImmediate(_instance);
            _instance = null;
            if (_scene.IsValid()) EditorSceneManager.ClosePreviewScene(_scene);
        }
    }
}
