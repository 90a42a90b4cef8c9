// Compiled by tools/unity_check.sh against the package: a script that uses UnityEngine.Scripting
// and the package's namespaces together, as game code does. [Preserve] must mean Unity's
// attribute: a public Byoc.Interop.PreserveAttribute made it ambiguous (CS0104).
using Byoc;
using Byoc.Interop;
using UnityEngine;
using UnityEngine.Scripting;

namespace Byoc.Tests
{
    [Preserve]
    public sealed class PreserveProbe : MonoBehaviour
    {
        [Preserve] public FaceAnimator animator;
        [Preserve] public ByocStatus lastStatus;

        [Preserve]
        public PreserveProbe() { }
    }
}
