using System;
using UnityEngine;
#if BYOC_INPUT_SYSTEM && ENABLE_INPUT_SYSTEM
using UnityEngine.InputSystem;
#endif

namespace Byoc
{
    /// <summary>Key presses through whichever input handling the project has active. With only
    /// the Input System active (every XR Interaction Toolkit project) the legacy Input class
    /// throws on every call, so the Input System's Keyboard is asked first when the package is
    /// installed (Byoc.Runtime's versionDefines set BYOC_INPUT_SYSTEM), the legacy manager only
    /// when Unity compiles it in (ENABLE_LEGACY_INPUT_MANAGER).</summary>
    public static class ByocInput
    {
        /// <summary>True in the frame the key went down; false without a keyboard (a standalone
        /// headset) or when the key has no Input System equivalent.</summary>
        public static bool GetKeyDown(KeyCode key)
        {
            if (key == KeyCode.None) return false;
#if BYOC_INPUT_SYSTEM && ENABLE_INPUT_SYSTEM
            Keyboard keyboard = Keyboard.current;
            string mapped = InputSystemKeyName(key);
            Key k;
            if (keyboard != null && mapped != null && Enum.TryParse(mapped, out k) && k != Key.None)
                return keyboard[k].wasPressedThisFrame;
#endif
#if ENABLE_LEGACY_INPUT_MANAGER
            return Input.GetKeyDown(key);
#else
            return false;
#endif
        }

        /// <summary>The name of the Input System's Key for a KeyCode (their names differ for
        /// digits, Return, Control, ...), or null for keys it does not have (mouse and joystick
        /// buttons).</summary>
        public static string InputSystemKeyName(KeyCode key)
        {
            string n = key.ToString();
            if (n.StartsWith("Mouse", StringComparison.Ordinal) || n.StartsWith("Joystick", StringComparison.Ordinal)) return null;
            if (n.Length == 6 && n.StartsWith("Alpha", StringComparison.Ordinal)) return "Digit" + n.Substring(5);
            if (n.StartsWith("Keypad", StringComparison.Ordinal))
            {
                string rest = n.Substring(6);
                switch (rest)
                {
                    case "Period": return "NumpadPeriod";
                    case "Divide": return "NumpadDivide";
                    case "Multiply": return "NumpadMultiply";
                    case "Minus": return "NumpadMinus";
                    case "Plus": return "NumpadPlus";
                    case "Enter": return "NumpadEnter";
                    case "Equals": return "NumpadEquals";
                    default: return rest.Length == 1 && char.IsDigit(rest[0]) ? "Numpad" + rest : null;
                }
            }
            switch (n)
            {
                case "Return": return "Enter";
                case "BackQuote": return "Backquote";
                case "LeftControl": return "LeftCtrl";
                case "RightControl": return "RightCtrl";
                case "LeftCommand": return "LeftCommand";
                case "RightCommand": return "RightCommand";
                case "LeftApple": return "LeftApple";
                case "RightApple": return "RightApple";
                case "LeftWindows": return "LeftWindows";
                case "RightWindows": return "RightWindows";
                case "AltGr": return "AltGr";
                case "Numlock": return "NumLock";
                case "CapsLock": return "CapsLock";
                case "ScrollLock": return "ScrollLock";
                case "SysReq": return "PrintScreen";
                case "Print": return "PrintScreen";
                case "Menu": return "ContextMenu";
                default: return n; // letters, F1-F15, Space, Tab, Escape, arrows, Home, ...
            }
        }
    }
}
