using System;
using System.IO;
using Byoc.Interop;
using UnityEditor;
using UnityEditor.AssetImporters;
using UnityEngine;

namespace Byoc.EditorTools
{
    /// <summary>Imports .byoc adapter files as ByocAdapterAsset (the bytes plus names and metrics,
    /// read through the native library). The import depends on the custom dependency
    /// ByocNativeState.DependencyName, whose value is the library's state: an adapter imported
    /// while the library could not load is imported again once it loads.</summary>
    [ScriptedImporter(2, "byoc")]
    public sealed class ByocAdapterImporter : ScriptedImporter
    {
        public override void OnImportAsset(AssetImportContext ctx)
        {
            ctx.DependsOnCustomDependency(ByocNativeState.DependencyName);
            string full = Path.GetFullPath(ctx.assetPath); // Unity maps relative Packages/... paths
            byte[] bytes = File.ReadAllBytes(full);
            var asset = ScriptableObject.CreateInstance<ByocAdapterAsset>();
            asset.name = Path.GetFileNameWithoutExtension(ctx.assetPath);
            string[] names = null;
            ByocAdapterMetrics metrics = default(ByocAdapterMetrics);
            try
            {
                using (var a = Adapter.Load(full))
                {
                    names = a.Names;
                    metrics = a.Metrics;
                }
            }
            catch (ByocException e)
            {
                ctx.LogImportError("not a usable BYOC adapter: " + e.Message);
            }
            catch (Exception e)
            {
                // the native library is missing for this editor platform: keep the bytes (players
                // load them), and import again when the library loads (the custom dependency)
                ctx.LogImportWarning("BYOC adapter imported without reading its names and metrics, because the native library did not load (" +
                    e.Message + "). It is imported again once the library loads.");
            }
            asset.SetData(bytes, names, metrics);
            ctx.AddObjectToAsset("adapter", asset);
            ctx.SetMainObject(asset);
        }
    }

    [CustomEditor(typeof(ByocAdapterAsset))]
    public sealed class ByocAdapterAssetEditor : UnityEditor.Editor
    {
        public override void OnInspectorGUI()
        {
            var a = (ByocAdapterAsset)target;
            EditorGUILayout.LabelField("Size", (a.Data.Length / 1024) + " KiB");
            if (a.BlendshapeNames.Length == 0 && a.Data.Length > 0)
            {
                EditorGUILayout.HelpBox("Imported while the BYOC native library could not load: names and metrics are unknown. " +
                    "It is imported again when the library loads (" + ByocNativeState.Describe() + ").", MessageType.Warning);
                return;
            }
            EditorGUILayout.LabelField("Blendshapes", a.BlendshapeNames.Length.ToString());
            EditorGUILayout.LabelField("Test MAE", a.TestMae.ToString("0.0000") + "   (predicting 0: " + a.ZeroMae.ToString("0.0000") + ", the mean: " + a.BaselineMae.ToString("0.0000") + ")");
            EditorGUILayout.LabelField("Ratio to the better trivial predictor", a.Ratio.ToString("0.00"));
            EditorGUILayout.LabelField("Fine-tunes", a.Finetunes.ToString());
            EditorGUILayout.LabelField("Names", EditorStyles.boldLabel);
            EditorGUILayout.HelpBox(string.Join(", ", a.BlendshapeNames), MessageType.None);
        }
    }
}
