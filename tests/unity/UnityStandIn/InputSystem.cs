// COMPILE CHECK ONLY - NOT the Input System. Stand-in for the members of com.unity.inputsystem
// (assembly Unity.InputSystem, 1.x) that the package uses: Keyboard.current[Key].wasPressedThisFrame.
using System;

namespace UnityEngine.InputSystem.Controls
{
    public class ButtonControl
    {
        public bool wasPressedThisFrame { get { throw new NotImplementedException(); } }
    }

    public class KeyControl : ButtonControl { }
}

namespace UnityEngine.InputSystem
{
    public enum Key
    {
        None = 0, Space = 1, Enter = 2, Tab = 3, Backquote = 4, Quote = 5, Semicolon = 6, Comma = 7, Period = 8, Slash = 9,
        A = 15, M = 27, N = 28, Z = 40, Digit1 = 41, Digit0 = 50, LeftShift = 51, RightShift = 52, LeftCtrl = 55, RightCtrl = 56,
        Escape = 60, LeftArrow = 61, RightArrow = 62, UpArrow = 63, DownArrow = 64, Backspace = 65, Delete = 71,
        NumpadEnter = 77, Numpad0 = 84, Numpad5 = 89, F1 = 94, F5 = 98, F12 = 105,
    }

    public class InputDevice { }

    public class Keyboard : InputDevice
    {
        public static Keyboard current { get { throw new NotImplementedException(); } }
        public Controls.KeyControl this[Key key] { get { throw new NotImplementedException(); } }
    }
}
