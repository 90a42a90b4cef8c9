using UnityEngine;
using UnityEngine.XR;

namespace Byoc
{
    /// <summary>Whether an XR headset renders and tracks: then the headset (or an IK rig) owns an
    /// avatar's head, and BlendshapeDriver leaves the head bone alone unless asked.</summary>
    public static class ByocXR
    {
        /// <summary>XRSettings.isDeviceActive (false without XR plug-in management).</summary>
        public static bool IsHeadsetActive { get { return XRSettings.isDeviceActive; } }

        /// <summary>True when this camera renders to a headset (its fieldOfView and pose belong
        /// to the device then).</summary>
        public static bool DrivesCamera(Camera camera)
        {
            return camera != null && (camera.stereoEnabled || IsHeadsetActive);
        }
    }
}
