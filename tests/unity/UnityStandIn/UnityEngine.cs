// COMPILE CHECK ONLY - NOT UNITY, NOT A TEST OF BEHAVIOUR.
//
// A minimal stand-in for the parts of the UnityEngine API that the BYOC package's scripts
// use, so that tools/unity_check.sh can compile unity/Runtime, unity/Editor and the sample
// with Mono's mcs (catching C# 8+ syntax, typos and API misuse against these signatures).
// Members mirror Unity 2021.3's signatures; bodies are empty or throw NotImplementedException.
// Nothing here is ever run. Add members as the scripts start using them.
//
// Compiled twice by tools/unity_check.sh: as Unity 2021.3 (no defines) and with
// UNITY_2023_1_OR_NEWER, where members Unity made obsolete carry [Obsolete] (warnings are
// errors there) and members it added exist. Pure enums and value types (KeyCode,
// RuntimePlatform) hold Unity's real values: tests/unity/RuntimeLogicTests.cs runs package
// code that only touches those.
using System;
using System.Collections;
using System.Collections.Generic;

namespace UnityEngine
{
    public class Object
    {
        public string name { get; set; }
        public HideFlags hideFlags { get; set; }
        public static void Destroy(Object obj) { }
        public static void DestroyImmediate(Object obj) { }
        public static T Instantiate<T>(T original) where T : Object { throw new NotImplementedException(); }
        public static T Instantiate<T>(T original, Transform parent) where T : Object { throw new NotImplementedException(); }
#if UNITY_2023_1_OR_NEWER
        [Obsolete("Object.FindObjectOfType has been deprecated. Use Object.FindFirstObjectByType instead or if finding any instance is acceptable the faster Object.FindAnyObjectByType")]
#endif
        public static T FindObjectOfType<T>() where T : Object { throw new NotImplementedException(); }
#if UNITY_2023_1_OR_NEWER
        public static T FindFirstObjectByType<T>() where T : Object { throw new NotImplementedException(); }
#endif
        public static bool operator ==(Object a, Object b) { return ReferenceEquals(a, b); }
        public static bool operator !=(Object a, Object b) { return !ReferenceEquals(a, b); }
        public static implicit operator bool(Object o) { return !ReferenceEquals(o, null); }
        public override bool Equals(object o) { return ReferenceEquals(this, o); }
        public override int GetHashCode() { return 0; }
    }

    [Flags]
    public enum HideFlags { None = 0, HideInHierarchy = 1, HideInInspector = 2, DontSaveInEditor = 4, NotEditable = 8, DontSaveInBuild = 16, DontUnloadUnusedAsset = 32, DontSave = 52, HideAndDontSave = 61 }

    public class Component : Object
    {
        public Transform transform { get { throw new NotImplementedException(); } }
        public GameObject gameObject { get { throw new NotImplementedException(); } }
        public string tag { get; set; }
        public T GetComponent<T>() { throw new NotImplementedException(); }
        public T GetComponentInChildren<T>(bool includeInactive) { throw new NotImplementedException(); }
        public T[] GetComponentsInChildren<T>() { throw new NotImplementedException(); }
        public T[] GetComponentsInChildren<T>(bool includeInactive) { throw new NotImplementedException(); }
    }

    public class Behaviour : Component
    {
        public bool enabled { get; set; }
        public bool isActiveAndEnabled { get { throw new NotImplementedException(); } }
    }

    public class Coroutine { }

    public class MonoBehaviour : Behaviour
    {
        public Coroutine StartCoroutine(IEnumerator routine) { throw new NotImplementedException(); }
        public void StopAllCoroutines() { }
    }

    public class ScriptableObject : Object
    {
        public static T CreateInstance<T>() where T : ScriptableObject { throw new NotImplementedException(); }
    }

    public sealed class GameObject : Object
    {
        public GameObject() { }
        public GameObject(string name) { }
        public GameObject(string name, params Type[] components) { }
        public Transform transform { get { throw new NotImplementedException(); } }
        public string tag { get; set; }
        public void SetActive(bool value) { }
        public T AddComponent<T>() where T : Component { throw new NotImplementedException(); }
        public T GetComponent<T>() { throw new NotImplementedException(); }
        public T GetComponentInChildren<T>(bool includeInactive) { throw new NotImplementedException(); }
        public T[] GetComponentsInChildren<T>(bool includeInactive) { throw new NotImplementedException(); }
    }

    public class Transform : Component, IEnumerable
    {
        public Vector3 position { get; set; }
        public Quaternion rotation { get; set; }
        public Quaternion localRotation { get; set; }
        public Vector3 localScale { get; set; }
        public Vector3 forward { get { throw new NotImplementedException(); } }
        public Vector3 up { get { throw new NotImplementedException(); } }
        public Vector3 right { get { throw new NotImplementedException(); } }
        public Transform parent { get; set; }
        public void SetParent(Transform p, bool worldPositionStays) { }
        public void SetPositionAndRotation(Vector3 position, Quaternion rotation) { }
        public bool IsChildOf(Transform parent) { throw new NotImplementedException(); }
        public IEnumerator GetEnumerator() { throw new NotImplementedException(); }
    }

    public struct Vector2
    {
        public float x, y;
        public Vector2(float x, float y) { this.x = x; this.y = y; }
    }

    public struct Vector3
    {
        public float x, y, z;
        public Vector3(float x, float y, float z) { this.x = x; this.y = y; this.z = z; }
        public static Vector3 zero { get { return new Vector3(); } }
        public static Vector3 right { get { return new Vector3(1, 0, 0); } }
        public static Vector3 up { get { return new Vector3(0, 1, 0); } }
        public static Vector3 down { get { return new Vector3(0, -1, 0); } }
        public static Vector3 forward { get { return new Vector3(0, 0, 1); } }
        public Vector3 normalized { get { throw new NotImplementedException(); } }
        public static Vector3 Cross(Vector3 lhs, Vector3 rhs) { throw new NotImplementedException(); }
        public float sqrMagnitude { get { return x * x + y * y + z * z; } }
        public static Vector3 operator +(Vector3 a, Vector3 b) { return new Vector3(a.x + b.x, a.y + b.y, a.z + b.z); }
        public static Vector3 operator -(Vector3 a, Vector3 b) { return new Vector3(a.x - b.x, a.y - b.y, a.z - b.z); }
        public static Vector3 operator -(Vector3 a) { return new Vector3(-a.x, -a.y, -a.z); }
        public static Vector3 operator *(Vector3 a, float d) { return new Vector3(a.x * d, a.y * d, a.z * d); }
        public static Vector3 operator *(float d, Vector3 a) { return new Vector3(a.x * d, a.y * d, a.z * d); }
    }

    public struct Quaternion
    {
        public float x, y, z, w;
        public Quaternion(float x, float y, float z, float w) { this.x = x; this.y = y; this.z = z; this.w = w; }
        public static Quaternion identity { get { return new Quaternion(0, 0, 0, 1); } }
        public static Quaternion Inverse(Quaternion q) { throw new NotImplementedException(); }
        public static Quaternion Slerp(Quaternion a, Quaternion b, float t) { throw new NotImplementedException(); }
        public static Quaternion Euler(float x, float y, float z) { throw new NotImplementedException(); }
        public static Quaternion LookRotation(Vector3 forward) { throw new NotImplementedException(); }
        public static Quaternion LookRotation(Vector3 forward, Vector3 upwards) { throw new NotImplementedException(); }
        public static float Dot(Quaternion a, Quaternion b) { throw new NotImplementedException(); }
        public static float Angle(Quaternion a, Quaternion b) { throw new NotImplementedException(); }
        public static Quaternion operator *(Quaternion a, Quaternion b) { throw new NotImplementedException(); }
        public static Vector3 operator *(Quaternion r, Vector3 p) { throw new NotImplementedException(); }
    }

    public struct Color
    {
        public float r, g, b, a;
        public Color(float r, float g, float b) { this.r = r; this.g = g; this.b = b; a = 1; }
        public Color(float r, float g, float b, float a) { this.r = r; this.g = g; this.b = b; this.a = a; }
        public static Color white { get { return new Color(1, 1, 1); } }
        public static Color red { get { return new Color(1, 0, 0); } }
    }

    public struct Color32
    {
        public byte r, g, b, a;
        public Color32(byte r, byte g, byte b, byte a) { this.r = r; this.g = g; this.b = b; this.a = a; }
    }

    public struct Rect
    {
        public Rect(float x, float y, float width, float height) { this.x = x; this.y = y; this.width = width; this.height = height; }
        public float x { get; set; }
        public float y { get; set; }
        public float width { get; set; }
        public float height { get; set; }
        public float xMax { get { return x + width; } }
        public float yMax { get { return y + height; } }
        public bool Contains(Vector2 point) { throw new NotImplementedException(); }
    }

    public struct Bounds
    {
        public Bounds(Vector3 center, Vector3 size) { this.center = center; this.size = size; }
        public Vector3 center { get; set; }
        public Vector3 size { get; set; }
        public Vector3 max { get { throw new NotImplementedException(); } }
        public Vector3 extents { get { throw new NotImplementedException(); } set { } }
        public void Encapsulate(Vector3 point) { }
        public void Encapsulate(Bounds bounds) { }
    }

    public static class Mathf
    {
        public const float Deg2Rad = 0.0174532924f;
        public static float Max(float a, float b) { return Math.Max(a, b); }
        public static float Clamp01(float value) { return value < 0f ? 0f : value > 1f ? 1f : value; }
        public static float Max(params float[] values) { throw new NotImplementedException(); }
        public static int Max(int a, int b) { return Math.Max(a, b); }
        public static float Min(float a, float b) { return Math.Min(a, b); }
        public static int Clamp(int v, int min, int max) { throw new NotImplementedException(); }
        public static float Clamp(float v, float min, float max) { throw new NotImplementedException(); }
        public static int RoundToInt(float f) { throw new NotImplementedException(); }
        public static int FloorToInt(float f) { throw new NotImplementedException(); }
        public static float Tan(float f) { throw new NotImplementedException(); }
        public static float Abs(float f) { return Math.Abs(f); }
        public static float Sin(float f) { throw new NotImplementedException(); }
        public static float Cos(float f) { throw new NotImplementedException(); }
    }

    public static class Debug
    {
        public static void Log(object message) { }
        public static void LogWarning(object message) { }
        public static void LogWarning(object message, Object context) { }
        public static void LogError(object message) { }
        public static void LogError(object message, Object context) { }
        public static void LogException(Exception exception) { }
    }

    public enum RuntimePlatform { OSXEditor = 0, OSXPlayer = 1, WindowsPlayer = 2, WindowsEditor = 7, IPhonePlayer = 8, Android = 11, LinuxPlayer = 13, LinuxEditor = 16, WebGLPlayer = 17 }

    public enum UserAuthorization { WebCam = 1, Microphone = 2 }

    public class AsyncOperation : YieldInstruction { }
    public class YieldInstruction { }

    public static class Application
    {
        public static string dataPath { get { throw new NotImplementedException(); } }
        public static string persistentDataPath { get { throw new NotImplementedException(); } }
        public static string streamingAssetsPath { get { throw new NotImplementedException(); } }
        public static string temporaryCachePath { get { throw new NotImplementedException(); } }
        public static RuntimePlatform platform { get { throw new NotImplementedException(); } }
        public static bool isPlaying { get { throw new NotImplementedException(); } }
        public static AsyncOperation RequestUserAuthorization(UserAuthorization mode) { throw new NotImplementedException(); }
        public static bool HasUserAuthorization(UserAuthorization mode) { throw new NotImplementedException(); }
    }

    public static class Time
    {
        public static double realtimeSinceStartupAsDouble { get { throw new NotImplementedException(); } }
        public static double timeAsDouble { get { throw new NotImplementedException(); } }
        public static float unscaledDeltaTime { get { throw new NotImplementedException(); } }
    }

    public enum KeyCode
    {
        None = 0, Backspace = 8, Tab = 9, Return = 13, Escape = 27, Space = 32, Comma = 44, Minus = 45, Period = 46, Slash = 47,
        Alpha0 = 48, Alpha1 = 49, Alpha2 = 50, Alpha9 = 57, BackQuote = 96,
        A = 97, H = 104, M = 109, N = 110, Z = 122, Delete = 127,
        Keypad0 = 256, Keypad5 = 261, Keypad9 = 265, KeypadPeriod = 266, KeypadEnter = 271,
        UpArrow = 273, DownArrow = 274, F1 = 282, F5 = 286, F12 = 293,
        RightShift = 303, LeftShift = 304, RightControl = 305, LeftControl = 306,
        Mouse0 = 323, Mouse1 = 324, JoystickButton0 = 330,
    }

    public static class Input
    {
        public static bool GetKeyDown(KeyCode key) { throw new NotImplementedException(); }
    }

    public static class SystemInfo
    {
        public static bool supportsAsyncGPUReadback { get { throw new NotImplementedException(); } }
    }

    public enum TextureFormat { RGBA32 = 4, ARGB32 = 5 }
    public enum RenderTextureFormat { ARGB32 = 0 }

    public class Texture : Object
    {
        public virtual int width { get; set; }
        public virtual int height { get; set; }
        public uint updateCount { get { throw new NotImplementedException(); } }
    }

    public sealed class Texture2D : Texture
    {
        public Texture2D(int width, int height, TextureFormat textureFormat, bool mipChain) { }
        public TextureFormat format { get { throw new NotImplementedException(); } }
        public void ReadPixels(Rect source, int destX, int destY, bool recalculateMipMaps) { }
        public void Apply(bool updateMipmaps) { }
        public Color32[] GetPixels32() { throw new NotImplementedException(); }
        public void SetPixels32(Color32[] colors) { }
        public Unity.Collections.NativeArray<T> GetRawTextureData<T>() where T : struct { throw new NotImplementedException(); }
    }

    public class RenderTexture : Texture
    {
        public RenderTexture(int width, int height, int depth, RenderTextureFormat format) { }
        public static RenderTexture active { get; set; }
        public int antiAliasing { get; set; }
        public bool Create() { throw new NotImplementedException(); }
        public void Release() { }
        public static RenderTexture GetTemporary(int width, int height, int depthBuffer, RenderTextureFormat format) { throw new NotImplementedException(); }
        public static void ReleaseTemporary(RenderTexture temp) { }
    }

    public sealed class WebCamTexture : Texture
    {
        public WebCamTexture(string deviceName, int requestedWidth, int requestedHeight, int requestedFPS) { }
        public static WebCamDevice[] devices { get { throw new NotImplementedException(); } }
        public bool isPlaying { get { throw new NotImplementedException(); } }
        public bool didUpdateThisFrame { get { throw new NotImplementedException(); } }
        public bool videoVerticallyMirrored { get { throw new NotImplementedException(); } }
        public void Play() { }
        public void Stop() { }
    }

    public struct WebCamDevice
    {
        public string name { get { throw new NotImplementedException(); } }
        public bool isFrontFacing { get { throw new NotImplementedException(); } }
    }

    public static class Graphics
    {
        public static void Blit(Texture source, RenderTexture dest) { }
    }

    public enum ScaleMode { StretchToFill = 0, ScaleAndCrop = 1, ScaleToFit = 2 }
    public enum TextAnchor { UpperLeft = 0, MiddleLeft = 3 }
    public enum FontStyle { Normal = 0, Bold = 1 }

    public class Mesh : Object
    {
        public int blendShapeCount { get { throw new NotImplementedException(); } }
        public int vertexCount { get { throw new NotImplementedException(); } }
        public Vector3[] vertices { get; set; }
        public string GetBlendShapeName(int shapeIndex) { throw new NotImplementedException(); }
        public int GetBlendShapeFrameCount(int shapeIndex) { throw new NotImplementedException(); }
        public void GetBlendShapeFrameVertices(int shapeIndex, int frameIndex, Vector3[] deltaVertices, Vector3[] deltaNormals, Vector3[] deltaTangents) { }
        public void MarkDynamic() { }
        public int[] triangles { get; set; }
        public Vector2[] uv { get; set; }
        public void RecalculateBounds() { }
        public void AddBlendShapeFrame(string shapeName, float frameWeight, Vector3[] deltaVertices, Vector3[] deltaNormals, Vector3[] deltaTangents) { }
    }

    public class Material : Object
    {
        public Material(Shader shader) { }
        public Material(Material source) { }
        public Texture mainTexture { get; set; }
    }

    public sealed class Shader : Object
    {
        public static Shader Find(string name) { throw new NotImplementedException(); }
    }

    public sealed class Font : Object
    {
        public Material material { get; set; }
    }

    public sealed class TextMesh : Component
    {
        public string text { get; set; }
        public Font font { get; set; }
        public int fontSize { get; set; }
        public float characterSize { get; set; }
        public TextAnchor anchor { get; set; }
        public Color color { get; set; }
    }

    public static class Resources
    {
        public static T GetBuiltinResource<T>(string path) where T : Object { throw new NotImplementedException(); }
    }

    public struct Hash128
    {
        public static Hash128 Compute(string data) { throw new NotImplementedException(); }
    }

    public class Renderer : Component
    {
        public bool enabled { get; set; }
        public Bounds bounds { get { throw new NotImplementedException(); } }
        public Material[] sharedMaterials { get; set; }
        public Material sharedMaterial { get; set; }
    }

    public sealed class MeshRenderer : Renderer { }

    public sealed class MeshFilter : Component
    {
        public Mesh sharedMesh { get; set; }
    }

    public class SkinnedMeshRenderer : Renderer
    {
        public Mesh sharedMesh { get; set; }
        public Transform[] bones { get; set; }
        public float GetBlendShapeWeight(int index) { throw new NotImplementedException(); }
        public void SetBlendShapeWeight(int index, float value) { }
        public void BakeMesh(Mesh mesh) { }
    }

    public enum HumanBodyBones { Neck = 9, Head = 10 }

    public class Animator : Behaviour
    {
        public bool isHuman { get { throw new NotImplementedException(); } }
        public Transform GetBoneTransform(HumanBodyBones humanBoneId) { throw new NotImplementedException(); }
    }

    public enum CameraClearFlags { Skybox = 1, SolidColor = 2 }
    [Flags] public enum CameraType { Game = 1, SceneView = 2, Preview = 4 }

    public class Camera : Behaviour
    {
        public static Camera main { get { throw new NotImplementedException(); } }
        public float fieldOfView { get; set; }
        public float nearClipPlane { get; set; }
        public float farClipPlane { get; set; }
        public CameraClearFlags clearFlags { get; set; }
        public Color backgroundColor { get; set; }
        public RenderTexture targetTexture { get; set; }
        public CameraType cameraType { get; set; }
        public bool stereoEnabled { get { throw new NotImplementedException(); } }
        public SceneManagement.Scene scene { get; set; }
        public void Render() { }
        public Vector3 WorldToScreenPoint(Vector3 position) { throw new NotImplementedException(); }
    }

    public enum LightType { Spot = 0, Directional = 1, Point = 2 }
    public enum LightShadows { None = 0, Hard = 1, Soft = 2 }

    public class Light : Behaviour
    {
        public LightType type { get; set; }
        public float intensity { get; set; }
        public LightShadows shadows { get; set; }
    }

    public class GUIContent
    {
        public GUIContent(string text) { }
        public GUIContent(string text, string tooltip) { }
    }

    public class GUIStyle
    {
        public static GUIStyle none { get { throw new NotImplementedException(); } }
    }

    public sealed class GUISkin : Object
    {
        public GUIStyle box { get { throw new NotImplementedException(); } }
    }

    public class GUILayoutOption { }

    public static class GUI
    {
        public static GUISkin skin { get { throw new NotImplementedException(); } }
        public static void DrawTexture(Rect position, Texture image, ScaleMode scaleMode, bool alphaBlend) { }
        public static void Label(Rect position, string text) { }
        public static void Label(Rect position, string text, GUIStyle style) { }
    }

    public static class GUILayout
    {
        public static void Label(string text, params GUILayoutOption[] options) { }
        public static bool Button(string text, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static void BeginArea(Rect screenRect, GUIStyle style) { }
        public static void EndArea() { }
        public static GUILayoutOption Width(float width) { throw new NotImplementedException(); }
        public static GUILayoutOption Height(float height) { throw new NotImplementedException(); }
        public static GUILayoutOption ExpandWidth(bool expand) { throw new NotImplementedException(); }
    }

    public static class GUILayoutUtility
    {
        public static Rect GetRect(float width, float height, params GUILayoutOption[] options) { throw new NotImplementedException(); }
    }

    public static class Screen
    {
        public static int width { get { throw new NotImplementedException(); } }
        public static int height { get { throw new NotImplementedException(); } }
    }

    public enum EventType { MouseDown = 0, MouseUp = 1, MouseDrag = 3, Repaint = 7 }

    public sealed class Event
    {
        public static Event current { get { throw new NotImplementedException(); } }
        public EventType type { get { throw new NotImplementedException(); } }
        public Vector2 mousePosition { get { throw new NotImplementedException(); } }
        public void Use() { }
    }

    public struct Keyframe
    {
        public Keyframe(float time, float value) { this.time = time; this.value = value; }
        public float time { get; set; }
        public float value { get; set; }
    }

    public class AnimationCurve
    {
        public AnimationCurve(params Keyframe[] keys) { }
        public int length { get { throw new NotImplementedException(); } }
        public Keyframe[] keys { get; set; }
    }

    public sealed class AnimationClip : Motion
    {
        public float frameRate { get; set; }
        public void SetCurve(string relativePath, Type type, string propertyName, AnimationCurve curve) { }
        public void EnsureQuaternionContinuity() { }
    }

    public class Motion : Object { }

    [AttributeUsage(AttributeTargets.Field)] public sealed class TooltipAttribute : Attribute { public TooltipAttribute(string tooltip) { } }
    [AttributeUsage(AttributeTargets.Field)] public sealed class HeaderAttribute : Attribute { public HeaderAttribute(string header) { } }
    [AttributeUsage(AttributeTargets.Field)] public sealed class RangeAttribute : Attribute { public RangeAttribute(float min, float max) { } }
    [AttributeUsage(AttributeTargets.Field)] public sealed class SerializeField : Attribute { }
    [AttributeUsage(AttributeTargets.Field)] public sealed class HideInInspector : Attribute { }
    [AttributeUsage(AttributeTargets.Class)] public sealed class AddComponentMenu : Attribute { public AddComponentMenu(string menuName) { } }
    [AttributeUsage(AttributeTargets.Class)] public sealed class DefaultExecutionOrder : Attribute { public DefaultExecutionOrder(int order) { } }
    [AttributeUsage(AttributeTargets.Class)] public sealed class RequireComponent : Attribute { public RequireComponent(Type requiredComponent) { } }
}

namespace UnityEngine.SceneManagement
{
    public struct Scene
    {
        public bool IsValid() { throw new NotImplementedException(); }
    }

    public static class SceneManager
    {
        public static void MoveGameObjectToScene(GameObject go, Scene scene) { }
    }
}

namespace UnityEngine.Rendering
{
    public struct AsyncGPUReadbackRequest
    {
        public bool hasError { get { throw new NotImplementedException(); } }
        public bool done { get { throw new NotImplementedException(); } }
        public Unity.Collections.NativeArray<T> GetData<T>(int layer = 0) where T : struct { throw new NotImplementedException(); }
    }

    public static class AsyncGPUReadback
    {
        public static AsyncGPUReadbackRequest Request(Texture src, int mipIndex, TextureFormat dstFormat, Action<AsyncGPUReadbackRequest> callback) { throw new NotImplementedException(); }
    }
}

namespace UnityEngine.Video
{
    public enum VideoRenderMode { CameraFarPlane = 0, CameraNearPlane = 1, RenderTexture = 2, MaterialOverride = 3, APIOnly = 4 }
    public enum VideoAudioOutputMode { None = 0, AudioSource = 1, Direct = 2 }
    public enum VideoSource { VideoClip = 0, Url = 1 }

    public sealed class VideoClip : Object { }

    public sealed class VideoPlayer : Behaviour
    {
        public delegate void EventHandler(VideoPlayer source);
        public delegate void FrameReadyEventHandler(VideoPlayer source, long frameIdx);
        public event EventHandler prepareCompleted;
        public event FrameReadyEventHandler frameReady;
        public VideoSource source { get; set; }
        public VideoClip clip { get; set; }
        public VideoRenderMode renderMode { get; set; }
        public VideoAudioOutputMode audioOutputMode { get; set; }
        public bool playOnAwake { get; set; }
        public bool isLooping { get; set; }
        public bool skipOnDrop { get; set; }
        public bool waitForFirstFrame { get; set; }
        public bool sendFrameReadyEvents { get; set; }
        public bool isPrepared { get { throw new NotImplementedException(); } }
        public Texture texture { get { throw new NotImplementedException(); } }
        public float frameRate { get { throw new NotImplementedException(); } }
        public ulong frameCount { get { throw new NotImplementedException(); } }
        public long frame { get; set; }
        public void Prepare() { }
        public void Play() { }
        public void Pause() { }
        public void StepForward() { }
        void Silence() { prepareCompleted(null); frameReady(null, 0); }
    }
}

namespace UnityEngine.Networking
{
    public class DownloadHandler : IDisposable
    {
        public string text { get { throw new NotImplementedException(); } }
        public byte[] data { get { throw new NotImplementedException(); } }
        public void Dispose() { }
    }

    public sealed class UnityWebRequestAsyncOperation : AsyncOperation { }

    public class UnityWebRequest : IDisposable
    {
        public enum Result { InProgress = 0, Success = 1, ConnectionError = 2, ProtocolError = 3, DataProcessingError = 4 }
        public static UnityWebRequest Get(string uri) { throw new NotImplementedException(); }
        public UnityWebRequestAsyncOperation SendWebRequest() { throw new NotImplementedException(); }
        public Result result { get { throw new NotImplementedException(); } }
        public string error { get { throw new NotImplementedException(); } }
        public DownloadHandler downloadHandler { get { throw new NotImplementedException(); } }
        public void Dispose() { }
    }
}

namespace UnityEngine.Android
{
    public struct Permission
    {
        public const string Camera = "android.permission.CAMERA";
        public static bool HasUserAuthorizedPermission(string permission) { throw new NotImplementedException(); }
        public static void RequestUserPermission(string permission) { }
    }
}

namespace Unity.Collections
{
    public struct NativeArray<T> : IDisposable where T : struct
    {
        public int Length { get { throw new NotImplementedException(); } }
        public void Dispose() { }
    }
}

namespace Unity.Collections.LowLevel.Unsafe
{
    public static class NativeArrayUnsafeUtility
    {
        public static unsafe void* GetUnsafeReadOnlyPtr<T>(NativeArray<T> nativeArray) where T : struct { throw new NotImplementedException(); }
        public static unsafe void* GetUnsafePtr<T>(NativeArray<T> nativeArray) where T : struct { throw new NotImplementedException(); }
    }
}

namespace UnityEngine.XR
{
    public static class XRSettings
    {
        public static bool isDeviceActive { get { throw new NotImplementedException(); } }
    }
}

namespace UnityEngine.Scripting
{
    [AttributeUsage(AttributeTargets.Assembly | AttributeTargets.Class | AttributeTargets.Struct | AttributeTargets.Enum | AttributeTargets.Constructor | AttributeTargets.Method | AttributeTargets.Property | AttributeTargets.Field | AttributeTargets.Event | AttributeTargets.Interface | AttributeTargets.Delegate, Inherited = false)]
    public class PreserveAttribute : Attribute { }
}
