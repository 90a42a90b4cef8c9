using System;
using System.IO;
using Byoc.Interop;
using UnityEditor;
using UnityEditor.AssetImporters;
using UnityEngine;

namespace Byoc.EditorTools
{
    /// <summary>Imports .byoc adapter files as ByocAdapterAsset (the bytes plus names and metrics,
    /// read through the native library when it loads).</summary>
    [ScriptedImporter(1, "byoc")]
    public sealed class ByocAdapterImporter : ScriptedImporter
    {
        public override void OnImportAsset(AssetImportContext ctx)
        {
            string full = Path.GetFullPath(ctx.assetPath); // resolves Packages/... too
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
                // the native library may be missing for this editor platform: keep the bytes
                ctx.LogImportWarning("BYOC adapter imported without reading it (" + e.Message + ")");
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
            EditorGUILayout.LabelField("Blendshapes", a.BlendshapeNames.Length.ToString());
            EditorGUILayout.LabelField("Test MAE", a.TestMae.ToString("0.0000") + "   (predicting 0: " + a.ZeroMae.ToString("0.0000") + ", the mean: " + a.BaselineMae.ToString("0.0000") + ")");
            EditorGUILayout.LabelField("Ratio to the better trivial predictor", a.Ratio.ToString("0.00"));
            EditorGUILayout.LabelField("Fine-tunes", a.Finetunes.ToString());
            EditorGUILayout.LabelField("Names", EditorStyles.boldLabel);
            EditorGUILayout.HelpBox(string.Join(", ", a.BlendshapeNames), MessageType.None);
        }
    }
}
