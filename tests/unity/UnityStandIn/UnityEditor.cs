// COMPILE CHECK ONLY - NOT UNITY. Stand-in for the UnityEditor API the package's editor scripts
// use (Unity 2021.3 signatures, empty bodies). See UnityEngine.cs.
using System;
using System.Collections.Generic;
using UnityEngine;
using UnityEngine.UIElements;

namespace UnityEditor
{

    public class EditorWindow : UnityEngine.ScriptableObject
    {
        public VisualElement rootVisualElement { get { throw new NotImplementedException(); } }
        public static T GetWindow<T>(string title) where T : EditorWindow { throw new NotImplementedException(); }
        public void Show() { }
        public void Repaint() { }
    }

    public class Editor : UnityEngine.ScriptableObject
    {
        public UnityEngine.Object target { get { throw new NotImplementedException(); } }
        public virtual void OnInspectorGUI() { }
        public bool DrawDefaultInspector() { throw new NotImplementedException(); }
    }

    [AttributeUsage(AttributeTargets.Class)]
    public sealed class CustomEditor : Attribute { public CustomEditor(Type inspectedType) { } }

    [AttributeUsage(AttributeTargets.Method)]
    public sealed class MenuItem : Attribute
    {
        public MenuItem(string itemName) { }
        public MenuItem(string itemName, bool isValidateFunction) { }
    }

    [AttributeUsage(AttributeTargets.Class)]
    public class InitializeOnLoadAttribute : Attribute { }

    public static class SessionState
    {
        public static bool GetBool(string key, bool defaultValue) { throw new NotImplementedException(); }
        public static void SetBool(string key, bool value) { }
        public static string GetString(string key, string defaultValue) { throw new NotImplementedException(); }
        public static void SetString(string key, string value) { }
    }

    public static class EditorApplication
    {
        public delegate void CallbackFunction();
        public static CallbackFunction update;
        public static CallbackFunction delayCall;
        public static double timeSinceStartup { get { throw new NotImplementedException(); } }
        public static void QueuePlayerLoopUpdate() { }
    }

    public static class EditorUtility
    {
        public static void DisplayProgressBar(string title, string info, float progress) { }
        public static bool DisplayCancelableProgressBar(string title, string info, float progress) { throw new NotImplementedException(); }
        public static void ClearProgressBar() { }
        public static bool DisplayDialog(string title, string message, string ok) { throw new NotImplementedException(); }
        public static bool DisplayDialog(string title, string message, string ok, string cancel) { throw new NotImplementedException(); }
        public static string SaveFilePanel(string title, string directory, string defaultName, string extension) { throw new NotImplementedException(); }
        public static string SaveFilePanelInProject(string title, string defaultName, string extension, string message) { throw new NotImplementedException(); }
        public static string OpenFilePanel(string title, string directory, string extension) { throw new NotImplementedException(); }
        public static GameObject CreateGameObjectWithHideFlags(string name, HideFlags flags, params Type[] components) { throw new NotImplementedException(); }
        public static void CopySerialized(UnityEngine.Object source, UnityEngine.Object dest) { }
        public static void SetDirty(UnityEngine.Object target) { }
    }

    public static class AssetDatabase
    {
        public static string GetAssetPath(UnityEngine.Object assetObject) { throw new NotImplementedException(); }
        public static string[] FindAssets(string filter) { throw new NotImplementedException(); }
        public static string GUIDToAssetPath(string guid) { throw new NotImplementedException(); }
        public static void ImportAsset(string path) { }
        public static void Refresh() { }
        public static void RegisterCustomDependency(string dependency, Hash128 hashOfValue) { }
        public static void SaveAssets() { }
        public static void CreateAsset(UnityEngine.Object asset, string path) { }
        public static T LoadAssetAtPath<T>(string assetPath) where T : UnityEngine.Object { throw new NotImplementedException(); }
    }

    public static class PrefabUtility
    {
        public static T GetCorrespondingObjectFromOriginalSource<T>(T componentOrGameObject) where T : UnityEngine.Object { throw new NotImplementedException(); }
    }

    public static class Undo
    {
        public static void RecordObject(UnityEngine.Object objectToUndo, string name) { }
    }

    public static class EditorGUIUtility
    {
        public static void PingObject(UnityEngine.Object obj) { }
    }

    public static class EditorStyles
    {
        public static GUIStyle boldLabel { get { throw new NotImplementedException(); } }
        public static GUIStyle whiteLabel { get { throw new NotImplementedException(); } }
    }

    public enum MessageType { None = 0, Info = 1, Warning = 2, Error = 3 }

    public static class EditorGUI
    {
        public static void DrawRect(Rect rect, Color color) { }
        public class DisabledScope : IDisposable
        {
            public DisabledScope(bool disabled) { }
            public void Dispose() { }
        }
    }

    public static class EditorGUILayout
    {
        public static void LabelField(string label, params GUILayoutOption[] options) { }
        public static void LabelField(string label, GUIStyle style, params GUILayoutOption[] options) { }
        public static void LabelField(string label, string label2, params GUILayoutOption[] options) { }
        public static UnityEngine.Object ObjectField(string label, UnityEngine.Object obj, Type objType, bool allowSceneObjects, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static int IntField(string label, int value, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static int IntField(GUIContent label, int value, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static float FloatField(string label, float value, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static float Slider(GUIContent label, float value, float leftValue, float rightValue, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static bool Toggle(GUIContent label, bool value, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static string TextField(string label, string text, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static void HelpBox(string message, MessageType type) { }
        public static void Space() { }
        public static Vector2 BeginScrollView(Vector2 scrollPosition, params GUILayoutOption[] options) { throw new NotImplementedException(); }
        public static void EndScrollView() { }
        public class HorizontalScope : IDisposable
        {
            public HorizontalScope(params GUILayoutOption[] options) { }
            public void Dispose() { }
        }
    }

    public sealed class GenericMenu
    {
        public delegate void MenuFunction();
        public void AddItem(GUIContent content, bool on, MenuFunction func) { }
        public void AddDisabledItem(GUIContent content) { }
        public void ShowAsContext() { }
    }

    public struct EditorCurveBinding
    {
        public string path;
        public string propertyName;
        public Type type;
        public static EditorCurveBinding FloatCurve(string inPath, Type inType, string inPropertyName) { throw new NotImplementedException(); }
    }

    public static class AnimationUtility
    {
        public enum TangentMode { Free = 0, Auto = 1, Linear = 2, Constant = 3, ClampedAuto = 4 }
        public static string CalculateTransformPath(Transform targetTransform, Transform root) { throw new NotImplementedException(); }
        public static void SetEditorCurve(AnimationClip clip, EditorCurveBinding binding, AnimationCurve curve) { }
        public static AnimationCurve GetEditorCurve(AnimationClip clip, EditorCurveBinding binding) { throw new NotImplementedException(); }
        public static EditorCurveBinding[] GetCurveBindings(AnimationClip clip) { throw new NotImplementedException(); }
        public static void SetKeyBroken(AnimationCurve curve, int index, bool broken) { }
        public static void SetKeyLeftTangentMode(AnimationCurve curve, int index, TangentMode tangentMode) { }
        public static void SetKeyRightTangentMode(AnimationCurve curve, int index, TangentMode tangentMode) { }
        public static TangentMode GetKeyLeftTangentMode(AnimationCurve curve, int index) { throw new NotImplementedException(); }
        public static TangentMode GetKeyRightTangentMode(AnimationCurve curve, int index) { throw new NotImplementedException(); }
    }
}

namespace UnityEditor.UIElements
{
    public class ObjectField : BaseField<UnityEngine.Object>
    {
        public ObjectField() { }
        public ObjectField(string label) { }
        public Type objectType { get; set; }
        public bool allowSceneObjects { get; set; }
    }

    public class IntegerField : BaseField<int>
    {
        public IntegerField() { }
        public IntegerField(string label) { }
    }
}

namespace UnityEditor.AssetImporters
{
    public class AssetImportContext
    {
        public string assetPath { get { throw new NotImplementedException(); } }
        public void AddObjectToAsset(string identifier, UnityEngine.Object obj) { }
        public void SetMainObject(UnityEngine.Object obj) { }
        public void LogImportError(string msg, UnityEngine.Object obj = null) { }
        public void LogImportWarning(string msg, UnityEngine.Object obj = null) { }
        public void DependsOnCustomDependency(string dependency) { }
    }

    public abstract class ScriptedImporter : UnityEngine.Object
    {
        public abstract void OnImportAsset(AssetImportContext ctx);
    }

    [AttributeUsage(AttributeTargets.Class)]
    public sealed class ScriptedImporterAttribute : Attribute
    {
        public ScriptedImporterAttribute(int version, string ext) { }
    }
}

namespace UnityEditor.SceneManagement
{
    public static class EditorSceneManager
    {
        public static UnityEngine.SceneManagement.Scene NewPreviewScene() { throw new NotImplementedException(); }
        public static bool ClosePreviewScene(UnityEngine.SceneManagement.Scene scene) { throw new NotImplementedException(); }
    }
}

namespace UnityEditor.Build
{
    public interface IOrderedCallback { int callbackOrder { get; } }
    public interface IPreprocessBuildWithReport : IOrderedCallback { void OnPreprocessBuild(UnityEditor.Build.Reporting.BuildReport report); }
}

namespace UnityEditor.Build.Reporting
{
    public sealed class BuildReport : UnityEngine.Object { }
}

namespace UnityEditor.PackageManager
{
    public enum PackageSource { Unknown = 0, Registry = 1, BuiltIn = 2, Embedded = 3, Local = 4, Git = 5, LocalTarball = 6 }

    public sealed class GitInfo
    {
        public string hash { get { throw new NotImplementedException(); } }
        public string revision { get { throw new NotImplementedException(); } }
    }

    public sealed class PackageInfo
    {
        public string name { get { throw new NotImplementedException(); } }
        public string packageId { get { throw new NotImplementedException(); } }
        public string resolvedPath { get { throw new NotImplementedException(); } }
        public PackageSource source { get { throw new NotImplementedException(); } }
        public GitInfo git { get { throw new NotImplementedException(); } }
        public static PackageInfo FindForAssetPath(string assetPath) { throw new NotImplementedException(); }
        public static PackageInfo FindForAssembly(System.Reflection.Assembly assembly) { throw new NotImplementedException(); }
    }
}
