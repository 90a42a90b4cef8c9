using System;
using System.Collections.Generic;
using System.Text;
using Byoc.Interop;
using UnityEngine;

namespace Byoc
{
    /// <summary>A per-binding override of one mesh blendshape:
    /// weight = clamp(coefficient * multiplier + offset, min, max) * 100.</summary>
    [Serializable]
    public class BlendshapeOverride
    {
        [Tooltip("Only this renderer (empty: every renderer with a blendshape of this name).")]
        public SkinnedMeshRenderer renderer;
        [Tooltip("The mesh's blendshape name (as the mesh spells it).")]
        public string blendshape = "";
        public float multiplier = 1f;
        public float offset = 0f;
        public float min = 0f;
        public float max = 1f;
    }

    /// <summary>Puts coefficients on a character: binds the adapter's names to the blendshapes of
    /// several SkinnedMeshRenderers (face, teeth, lashes, ...) by name (exact, normalised, then
    /// fuzzy; one coefficient may drive many blendshapes), sets their weights (scale 100), and
    /// turns a head (and optionally neck) bone by the head rotation. Follows a FaceAnimator when
    /// one is set; Bind / Apply / ApplyHeadRotation also work on their own (the editor tools use
    /// them). Its bindings are native handles: freed in OnDisable / OnDestroy / Unbind.</summary>
    [AddComponentMenu("BYOC/Blendshape Driver")]
    public class BlendshapeDriver : MonoBehaviour
    {
        [Tooltip("The animator to follow (optional).")]
        public FaceAnimator faceAnimator;
        public List<SkinnedMeshRenderer> renderers = new List<SkinnedMeshRenderer>();
        [Tooltip("Fuzzy name similarity needed to bind (1: exact and normalised names only).")]
        [Range(0f, 1f)] public float fuzzyThreshold = Binding.DefaultThreshold;
        [Tooltip("Mesh weight at coefficient 1 (SkinnedMeshRenderer weights go to 100).")]
        public float weightScale = Binding.UnityScale;
        public List<BlendshapeOverride> overrides = new List<BlendshapeOverride>();

        [Header("Head")]
        public bool driveHead = true;
        [Tooltip("Also rotate the head while an XR headset is active. Off (the default): in XR the headset or an IK rig drives an avatar's head, and the driver leaves the bones alone.")]
        public bool driveHeadInXR = false;
        [Tooltip("The character's root (its forward is the face's forward); default: this transform.")]
        public Transform characterRoot;
        public Transform headBone;
        [Tooltip("Optional: takes neckShare of the rotation; the head gets the whole of it in the end.")]
        public Transform neckBone;
        [Range(0f, 1f)] public float neckShare = 0.3f;
        [Range(0f, 1f)] public float headRotationWeight = 1f;
        [Tooltip("The character faces +Z (most imported characters); off when it faces -Z like a camera.")]
        public bool characterFacesPositiveZ = true;

        /// <summary>One renderer's binding and its weights.</summary>
        public sealed class BoundRenderer
        {
            public SkinnedMeshRenderer Renderer;
            public Binding Binding;
            public string[] MeshNames;
            /// <summary>Mesh blendshape indices the binding drives.</summary>
            public int[] BoundIndices;
            /// <summary>Current weights of every mesh blendshape (unbound ones keep their values).</summary>
            public float[] Weights;
            public float[] RestWeights;
        }

        readonly List<BoundRenderer> _bound = new List<BoundRenderer>();
        string[] _sourceNames;
        bool _restCaptured;
        bool _headDriven;
        Quaternion _headRestInRoot, _neckRestInRoot, _headParentRestInRoot, _neckParentRestInRoot;
        Quaternion _headLocalRest, _neckLocalRest;

        public IList<BoundRenderer> Bound { get { return _bound.AsReadOnly(); } }
        public bool IsBound { get { return _sourceNames != null; } }
        public string[] SourceNames { get { return _sourceNames == null ? null : (string[])_sourceNames.Clone(); } }
        Transform Root { get { return characterRoot != null ? characterRoot : transform; } }

        void OnEnable()
        {
            if (faceAnimator != null) faceAnimator.Updated += OnAnimatorUpdated;
        }

        void OnDisable()
        {
            if (faceAnimator != null) faceAnimator.Updated -= OnAnimatorUpdated;
            Unbind();
        }

        void OnDestroy()
        {
            Unbind();
        }

        void OnAnimatorUpdated(FaceAnimator a)
        {
            if (!a.HasFace || a.Coefficients == null) return;
            if (!IsBound || !SameNames(_sourceNames, a.BlendshapeNames)) Bind(a.BlendshapeNames);
            Apply(a.Coefficients);
            if (DrivesHeadNow) ApplyHeadRotation(a.HeadRotation);
            else if (_headDriven) RestorePose(); // XR started: hand the head back once
        }

        static bool SameNames(string[] a, string[] b)
        {
            if (a == null || b == null || a.Length != b.Length) return false;
            for (int i = 0; i < a.Length; i++) if (a[i] != b[i]) return false;
            return true;
        }

        /// <summary>Finds the SkinnedMeshRenderers with blendshapes under this object when none are set.</summary>
        public void CollectRenderers()
        {
            renderers.Clear();
            foreach (var r in Root.GetComponentsInChildren<SkinnedMeshRenderer>(true))
                if (r.sharedMesh != null && r.sharedMesh.blendShapeCount > 0) renderers.Add(r);
        }

        /// <summary>Binds `sourceNames` (the adapter's, in output order) to every renderer's
        /// blendshapes and applies the overrides. Also captures the head's rest pose.</summary>
        public void Bind(string[] sourceNames)
        {
            if (sourceNames == null) throw new ArgumentNullException("sourceNames");
            Unbind();
            if (renderers.Count == 0) CollectRenderers();
            foreach (var r in renderers)
            {
                if (r == null || r.sharedMesh == null || r.sharedMesh.blendShapeCount == 0) continue;
                Mesh mesh = r.sharedMesh;
                var meshNames = new string[mesh.blendShapeCount];
                for (int i = 0; i < meshNames.Length; i++) meshNames[i] = mesh.GetBlendShapeName(i);
                Binding b = Binding.Create(sourceNames, meshNames, weightScale, fuzzyThreshold);
                var entries = b.Entries();
                var bound = new BoundRenderer
                {
                    Renderer = r,
                    Binding = b,
                    MeshNames = meshNames,
                    BoundIndices = new int[entries.Length],
                    Weights = new float[meshNames.Length],
                    RestWeights = new float[meshNames.Length],
                };
                for (int i = 0; i < entries.Length; i++) bound.BoundIndices[i] = (int)entries[i].MeshIndex;
                for (int i = 0; i < meshNames.Length; i++) bound.Weights[i] = bound.RestWeights[i] = r.GetBlendShapeWeight(i);
                _bound.Add(bound);
                ApplyOverrides(bound);
            }
            _sourceNames = (string[])sourceNames.Clone();
            CaptureRestPose();
        }

        void ApplyOverrides(BoundRenderer b)
        {
            foreach (var o in overrides)
            {
                if (o == null || string.IsNullOrEmpty(o.blendshape)) continue;
                if (o.renderer != null && o.renderer != b.Renderer) continue;
                int index = Array.IndexOf(b.MeshNames, o.blendshape);
                if (index < 0)
                {
                    for (int i = 0; i < b.MeshNames.Length; i++)
                        if (string.Equals(b.MeshNames[i], o.blendshape, StringComparison.OrdinalIgnoreCase)) { index = i; break; }
                }
                if (index < 0)
                {
                    if (o.renderer != null) Debug.LogWarning("BYOC: override for '" + o.blendshape + "': no such blendshape on " + b.Renderer.name, this);
                    continue;
                }
                if (Array.IndexOf(b.BoundIndices, index) < 0)
                {
                    Debug.LogWarning("BYOC: override for '" + o.blendshape + "' on " + b.Renderer.name + ": that blendshape is not bound to any coefficient", this);
                    continue;
                }
                b.Binding.SetOverride(index, o.multiplier, o.offset, o.min, o.max);
            }
        }

        /// <summary>Frees the bindings and puts the rest weights and head pose back.</summary>
        public void Unbind()
        {
            foreach (var b in _bound)
            {
                if (b.Renderer != null)
                    foreach (int i in b.BoundIndices) b.Renderer.SetBlendShapeWeight(i, b.RestWeights[i]);
                b.Binding.Dispose();
            }
            _bound.Clear();
            RestorePose();
            _sourceNames = null;
        }

        /// <summary>Computes every renderer's weights from coefficients (no renderer is touched).</summary>
        public void Evaluate(float[] coefficients)
        {
            foreach (var b in _bound) b.Binding.Apply(coefficients, b.Weights);
        }

        /// <summary>Sets the bound blendshape weights from coefficients (adapter output order).</summary>
        public void Apply(float[] coefficients)
        {
            if (!IsBound) throw new InvalidOperationException("BlendshapeDriver.Apply before Bind");
            foreach (var b in _bound)
            {
                if (b.Renderer == null) continue;
                b.Binding.Apply(coefficients, b.Weights);
                foreach (int i in b.BoundIndices) b.Renderer.SetBlendShapeWeight(i, b.Weights[i]);
            }
        }

        /// <summary>Remembers the bones' rest rotations (relative to the root); Bind does it.</summary>
        public void CaptureRestPose()
        {
            Quaternion inv = Quaternion.Inverse(Root.rotation);
            if (headBone != null)
            {
                _headRestInRoot = inv * headBone.rotation;
                _headParentRestInRoot = inv * (headBone.parent != null ? headBone.parent.rotation : Quaternion.identity);
                _headLocalRest = headBone.localRotation;
            }
            if (neckBone != null)
            {
                _neckRestInRoot = inv * neckBone.rotation;
                _neckParentRestInRoot = inv * (neckBone.parent != null ? neckBone.parent.rotation : Quaternion.identity);
                _neckLocalRest = neckBone.localRotation;
            }
            _restCaptured = true;
        }

        void RestorePose()
        {
            // bones this driver never turned are left to whoever drives them (XR, IK)
            if (!_restCaptured || !_headDriven) return;
            _headDriven = false;
            if (headBone != null) headBone.localRotation = _headLocalRest;
            if (neckBone != null) neckBone.localRotation = _neckLocalRest;
        }

        /// <summary>The local rotations of the neck and head bones for a head rotation in Unity's
        /// convention (HeadPose.ToUnity). Used by ApplyHeadRotation and the AnimationClip export.</summary>
        public void ComputeHeadLocalRotations(Quaternion unityRotation, out Quaternion neckLocal, out Quaternion headLocal)
        {
            if (!_restCaptured) CaptureRestPose();
            Quaternion d = characterFacesPositiveZ ? HeadPose.ForCharacterFacingPositiveZ(unityRotation) : unityRotation;
            d = Quaternion.Slerp(Quaternion.identity, d, headRotationWeight);
            // everything below is relative to the root, so the result does not depend on where
            // the character stands
            Quaternion neckDelta = Quaternion.identity;
            neckLocal = _neckLocalRest;
            if (neckBone != null)
            {
                neckDelta = Quaternion.Slerp(Quaternion.identity, d, neckShare);
                Quaternion neckNew = neckDelta * _neckRestInRoot;
                neckLocal = Quaternion.Inverse(_neckParentRestInRoot) * neckNew;
            }
            headLocal = _headLocalRest;
            if (headBone != null)
            {
                Quaternion headNew = d * _headRestInRoot;
                // the head's parent moved with the neck (when the neck is above it)
                Quaternion parentNew = (neckBone != null && headBone.IsChildOf(neckBone)) ? neckDelta * _headParentRestInRoot : _headParentRestInRoot;
                headLocal = Quaternion.Inverse(parentNew) * headNew;
            }
        }

        /// <summary>driveHead, unless an XR headset is active and driveHeadInXR is off.</summary>
        public bool DrivesHeadNow { get { return driveHead && (driveHeadInXR || !ByocXR.IsHeadsetActive); } }

        /// <summary>Turns the head (and neck) bone by a rotation in Unity's convention.</summary>
        public void ApplyHeadRotation(Quaternion unityRotation)
        {
            if (headBone == null && neckBone == null) return;
            _headDriven = true;
            Quaternion neckLocal, headLocal;
            ComputeHeadLocalRotations(unityRotation, out neckLocal, out headLocal);
            if (neckBone != null) neckBone.localRotation = neckLocal;
            if (headBone != null) headBone.localRotation = headLocal;
        }

        /// <summary>A likely head bone under root: a humanoid Animator's Head, else a transform
        /// named like a head ("Head", "J_Bip_C_Head", "mixamorig:Head", ...), else null.</summary>
        public static Transform FindHeadBone(Transform root)
        {
            var animator = root.GetComponentInChildren<Animator>(true);
            if (animator != null && animator.isHuman)
            {
                Transform h = animator.GetBoneTransform(HumanBodyBones.Head);
                if (h != null) return h;
            }
            Transform best = null;
            int bestScore = 0;
            foreach (var t in root.GetComponentsInChildren<Transform>(true))
            {
                string n = t.name.ToLowerInvariant();
                int score = 0;
                if (n == "head" || n.EndsWith(":head") || n.EndsWith("_head") || n.EndsWith(".head") || n.EndsWith(" head")) score = 3;
                else if (n.Contains("head") && !n.Contains("end") && !n.Contains("top") && !n.Contains("nub") && t.GetComponent<Renderer>() == null) score = 1;
                if (score > bestScore) { best = t; bestScore = score; }
            }
            return best;
        }

        /// <summary>What bound to what, and what did not (for the inspector and logs).</summary>
        public string Describe()
        {
            if (!IsBound) return "not bound";
            var sb = new StringBuilder();
            var used = new bool[_sourceNames.Length];
            foreach (var b in _bound)
            {
                var entries = b.Binding.Entries();
                sb.Append(b.Renderer != null ? b.Renderer.name : "(missing)").Append(": ")
                  .Append(entries.Length).Append(" of ").Append(b.MeshNames.Length).Append(" blendshapes bound\n");
                foreach (var e in entries)
                {
                    used[e.SourceIndex] = true;
                    if (e.Kind != MatchKind.Exact)
                        sb.Append("  ").Append(b.MeshNames[e.MeshIndex]).Append(" <- ").Append(_sourceNames[e.SourceIndex])
                          .Append(e.Kind == MatchKind.Fuzzy ? " (fuzzy " + e.Similarity.ToString("0.00") + ")\n" : " (normalised)\n");
                }
                foreach (int m in b.Binding.UnmatchedMesh()) sb.Append("  unbound: ").Append(b.MeshNames[m]).Append('\n');
            }
            for (int i = 0; i < used.Length; i++)
                if (!used[i]) sb.Append("coefficient driving nothing: ").Append(_sourceNames[i]).Append('\n');
            return sb.ToString();
        }
    }
}
