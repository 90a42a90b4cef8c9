#!/usr/bin/env python3
"""Static checks of the Unity package (no Unity needed), run by tools/unity_check.sh.

    tools/unity_static_check.py PACKAGE_DIR [--lib LIBBYOC] [--require-platforms P1,P2,...]
    tools/unity_static_check.py --plugins-dir DIR [--require-platforms ...]   (plugins only:
        DIR stands for Plugins/, e.g. a project's Assets/Plugins/BYOC)

What Unity would reject or break on at import, build or run time, that the compile check
against tests/unity/UnityStandIn cannot see:

  [modules]   every UnityEngine.* / UnityEditor.* namespace (and the root-namespace types of
              optional built-in modules: AnimationClip, GUILayout, WebCamTexture, ...) used by
              a script is provided by a module declared in package.json's dependencies
              (com.unity.modules.*); namespaces of optional packages (Input System, glTFast)
              are used only under #if of a versionDefines symbol of the script's asmdef.
  [input]     the legacy Input class (which throws on every call when only the Input System is
              active, as in XR Interaction Toolkit projects) is used only under
              #if ENABLE_LEGACY_INPUT_MANAGER.
  [usage]     rules for APIs that compile but misbehave: a script that sets a camera's
              fieldOfView asks whether XR drives that camera; one that creates a glTFast
              GltfImport disposes it; one that turns a head bone asks whether a headset is active.
  [deps]      package.json does not hard-depend on a package only a sample uses.
  [asmdef]    asmdef references resolve (to an asmdef of the package, Unity's test runner,
              or a declared or versionDefines-guarded package assembly); versionDefines name
              known packages, have valid expressions and their symbols are used; test
              assemblies are EditMode (Editor only) as the README says.
  [dllimport] every DllImport entry point of the shipped scripts is in LIBBYOC's export
              table (nm -D --defined-only) -- with --lib.
  [samples]   every sample path of package.json is a folder of the package itself.
  [plugins]   every native library under Plugins/ has a .meta whose PluginImporter settings
              enable exactly its platform (Editor OS/CPU, Standalone, Android ARM64, iOS), a
              file of that platform's format, no two same-named plugins enabled for one
              target; Plugins/platforms.json (written by tools/unity_package.sh) lists only
              platforms whose files are all there; --require-platforms must be among them.

Every failure is printed as "unity_static_check: FAILED [check] ..." and the exit code is 1.
"""
import json
import os
import re
import subprocess
import sys

# ---- tables --------------------------------------------------------------------------------

# namespace -> built-in module packages it needs (None: always present, no package)
NAMESPACE_MODULES = {
    "UnityEngine": None,
    "UnityEditor": None,
    "Unity.Collections": None,
    "Unity.Collections.LowLevel.Unsafe": None,
    "UnityEngine.Rendering": None,
    "UnityEngine.SceneManagement": None,
    "UnityEngine.Scripting": None,
    "UnityEngine.Serialization": None,
    "UnityEngine.Profiling": None,
    "UnityEditor.AssetImporters": None,
    "UnityEditor.Build": None,
    "UnityEditor.Build.Reporting": None,
    "UnityEditor.SceneManagement": None,
    "UnityEditor.Callbacks": None,
    "UnityEditor.PackageManager": None,
    "UnityEditor.PackageManager.Requests": None,
    "UnityEngine.Video": ["com.unity.modules.video"],
    "UnityEngine.Networking": ["com.unity.modules.unitywebrequest"],
    "UnityEngine.Android": ["com.unity.modules.androidjni"],
    "UnityEngine.UIElements": ["com.unity.modules.uielements"],
    "UnityEditor.UIElements": ["com.unity.modules.uielements"],
    "UnityEngine.XR": ["com.unity.modules.vr", "com.unity.modules.xr"],
    "UnityEngine.Audio": ["com.unity.modules.audio"],
    "UnityEngine.AI": ["com.unity.modules.ai"],
    "UnityEngine.Animations": ["com.unity.modules.animation"],
    "UnityEngine.Playables": ["com.unity.modules.director"],
    "UnityEngine.Tilemaps": ["com.unity.modules.tilemap"],
}

# root-namespace types implemented in optional modules (UnityEngine.<X>Module)
TYPE_MODULES = {
    "AnimationClip": "com.unity.modules.animation",
    "Animator": "com.unity.modules.animation",
    "Animation": "com.unity.modules.animation",
    "AnimationUtility": "com.unity.modules.animation",
    "AnimatorOverrideController": "com.unity.modules.animation",
    "GUI": "com.unity.modules.imgui",
    "GUILayout": "com.unity.modules.imgui",
    "GUIStyle": "com.unity.modules.imgui",
    "GUIContent": "com.unity.modules.imgui",
    "GUISkin": "com.unity.modules.imgui",
    "GUIUtility": "com.unity.modules.imgui",
    "OnGUI": "com.unity.modules.imgui",
    "IMGUIContainer": "com.unity.modules.imgui",
    "WebCamTexture": "com.unity.modules.audio",
    "WebCamDevice": "com.unity.modules.audio",
    "AudioSource": "com.unity.modules.audio",
    "AudioClip": "com.unity.modules.audio",
    "ImageConversion": "com.unity.modules.imageconversion",
    "EncodeToPNG": "com.unity.modules.imageconversion",
    "LoadImage": "com.unity.modules.imageconversion",
    "JsonUtility": "com.unity.modules.jsonserialize",
    "Physics": "com.unity.modules.physics",
    "Rigidbody": "com.unity.modules.physics",
    "Collider": "com.unity.modules.physics",
    "BoxCollider": "com.unity.modules.physics",
    "MeshCollider": "com.unity.modules.physics",
    "CreatePrimitive": "com.unity.modules.physics",
    "Canvas": "com.unity.modules.ui",
    "ParticleSystem": "com.unity.modules.particlesystem",
}

# namespaces of optional (non built-in) packages -> (assembly, packages providing it)
OPTIONAL_NAMESPACES = {
    "UnityEngine.InputSystem": ("Unity.InputSystem", ["com.unity.inputsystem"]),
    "GLTFast": ("glTFast", ["com.unity.cloud.gltfast", "com.atteneder.gltfast"]),
}
# assemblies other packages provide -> the packages
PACKAGE_ASSEMBLIES = {
    "glTFast": ["com.unity.cloud.gltfast", "com.atteneder.gltfast"],
    "Unity.InputSystem": ["com.unity.inputsystem"],
}
# assemblies of Unity's Test Framework (only with the UNITY_INCLUDE_TESTS constraint)
TEST_RUNNER_ASSEMBLIES = {"UnityEngine.TestRunner", "UnityEditor.TestRunner"}

# Plugins/<folder>: platform id, library names, file format, the targets it must enable
PLATFORMS = {
    "linux-x86_64": {
        "folder": "Plugins/Linux/x86_64",
        "files": ["libbyoc.so", "libonnxruntime.so"],
        "format": "elf-x86_64",
        "editor": ("Linux", "x86_64"),
        "enable": {"Standalone: Linux64": "x86_64"},
    },
    "windows-x86_64": {
        "folder": "Plugins/Windows/x86_64",
        "files": ["byoc.dll", "onnxruntime.dll"],
        "format": "pe",
        "editor": ("Windows", "x86_64"),
        "enable": {"Standalone: Win64": "x86_64"},
    },
    "macos-universal": {
        "folder": "Plugins/macOS",
        "files": ["libbyoc.dylib", "libonnxruntime.dylib"],
        "format": "macho",
        "editor": ("OSX", "AnyCPU"),
        "enable": {"Standalone: OSXUniversal": "AnyCPU"},
    },
    "android-arm64-v8a": {
        "folder": "Plugins/Android/arm64-v8a",
        "files": ["libbyoc.so", "libonnxruntime.so"],
        "format": "elf-aarch64",
        "editor": None,
        "enable": {"Android: Android": "ARM64"},
    },
    "ios": {
        "folder": "Plugins/iOS",
        "files": ["libbyoc.a"],
        "format": "ar",
        "editor": None,
        "enable": {"iPhone: iOS": "AnyCPU"},
    },
}
ALL_TARGETS = ["Standalone: Linux64", "Standalone: Win64", "Standalone: OSXUniversal", "Android: Android", "iPhone: iOS"]
NATIVE_EXT = (".so", ".dll", ".dylib", ".a", ".bundle")

failures = []
reported = set()  # (file, what): one report per file


def fail(check, msg, key=None):
    if key is not None:
        if key in reported:
            return
        reported.add(key)
    failures.append((check, msg))
    print("unity_static_check: FAILED [%s] %s" % (check, msg))


def rel(pkg, p):
    return os.path.relpath(p, pkg)


# ---- C# reading ----------------------------------------------------------------------------

def strip_code(text):
    """Comments and string/char literals blanked (lines kept), preprocessor lines kept."""
    out = []
    i, n = 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * text.count("\n", i, j))
            i = j
        elif c == '@' and i + 1 < n and text[i + 1] == '"':
            j = i + 2
            while j < n:
                if text[j] == '"' and j + 1 < n and text[j + 1] == '"':
                    j += 2
                elif text[j] == '"':
                    break
                else:
                    j += 1
            out.append('""' + "\n" * text.count("\n", i, j))
            i = j + 1
        elif c == '"' or c == "'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def lines_with_conditions(text):
    """(line, [enclosing #if/#elif conditions]) for each code line."""
    stack = []  # list of lists of conditions seen in the current #if chain
    res = []
    for line in strip_code(text).split("\n"):
        s = line.strip()
        m = re.match(r"#\s*(if|elif|else|endif)\b(.*)", s)
        if m:
            kw, cond = m.group(1), m.group(2).strip()
            if kw == "if":
                stack.append([cond])
            elif kw == "elif" and stack:
                stack[-1].append(cond)
            elif kw == "else" and stack:
                stack[-1].append("!(" + " || ".join(stack[-1]) + ")")
            elif kw == "endif" and stack:
                stack.pop()
            continue
        res.append((line, [c for chain in stack for c in chain[-1:]]))
    return res


def symbols_in(conds):
    out = set()
    for c in conds:
        out.update(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", c))
    return out


def find_asmdefs(pkg):
    res = {}
    for d, dirs, files in os.walk(pkg):
        dirs[:] = [x for x in dirs if not x.startswith(".")]
        for f in files:
            if f.endswith(".asmdef"):
                p = os.path.join(d, f)
                try:
                    res[p] = json.load(open(p, encoding="utf-8"))
                except ValueError as e:
                    fail("asmdef", "%s is not valid JSON: %s" % (rel(pkg, p), e))
    return res


def owning_asmdef(path, asmdefs):
    d = os.path.dirname(path)
    while True:
        for p in asmdefs:
            if os.path.dirname(p) == d:
                return p
        nd = os.path.dirname(d)
        if nd == d:
            return None
        d = nd


def cs_files(pkg):
    for d, dirs, files in os.walk(pkg):
        dirs[:] = sorted(x for x in dirs if not x.startswith("."))
        for f in sorted(files):
            if f.endswith(".cs"):
                yield os.path.join(d, f)


def version_define_symbols(asm, packages):
    return {v.get("define") for v in asm.get("versionDefines", []) if v.get("name") in packages and v.get("define")}


# ---- checks --------------------------------------------------------------------------------

def check_modules(pkg, manifest, asmdefs):
    deps = set(manifest.get("dependencies", {}))
    for path in cs_files(pkg):
        asm_path = owning_asmdef(path, asmdefs)
        asm = asmdefs.get(asm_path, {})
        text = open(path, encoding="utf-8").read()
        for no, (line, conds) in enumerate(lines_with_conditions(text), 1):
            used = []
            m = re.match(r"\s*using\s+(static\s+|[A-Za-z_]\w*\s*=\s*)?([A-Za-z_][\w.]*)\s*;", line)
            if m:
                ns = m.group(2)
                if m.group(1) and ns not in NAMESPACE_MODULES and ns not in OPTIONAL_NAMESPACES:
                    ns = ns.rsplit(".", 1)[0]  # `using static T;` / `using X = N.T;`: the type's namespace
                used.append(ns)
            for q in re.findall(r"\b((?:UnityEngine|UnityEditor|GLTFast)(?:\.[A-Z]\w*)+)", line):
                # longest known namespace prefix of a qualified name
                parts = q.split(".")
                for k in range(len(parts), 0, -1):
                    ns = ".".join(parts[:k])
                    if ns in NAMESPACE_MODULES or ns in OPTIONAL_NAMESPACES:
                        used.append(ns)
                        break
            where = "%s:%d" % (rel(pkg, path), no)
            for ns in used:
                if not (ns.startswith("Unity") or ns in OPTIONAL_NAMESPACES):
                    continue  # System.*, Byoc.*
                if ns in OPTIONAL_NAMESPACES:
                    assembly, packages = OPTIONAL_NAMESPACES[ns]
                    guards = version_define_symbols(asm, packages)
                    if any(p in deps for p in packages):
                        continue
                    if not guards or not (guards & symbols_in(conds)):
                        fail("modules", "%s uses %s (package %s, not a dependency) outside #if of a versionDefines symbol of %s" %
                             (where, ns, " or ".join(packages), os.path.basename(asm_path or "no asmdef")))
                    continue
                if ns not in NAMESPACE_MODULES:
                    fail("modules", "%s uses namespace %s, which is not in tools/unity_static_check.py's module table (add which com.unity.modules.* provides it)" % (where, ns))
                    continue
                for mod in NAMESPACE_MODULES[ns] or []:
                    if mod not in deps:
                        fail("modules", "%s uses %s: package.json must depend on the built-in module %s" % (where, ns, mod), (path, ns, mod))
            if re.search(r"(?<![\w.])(?:UnityEngine\.)?Input\.(?:Get\w+|mousePosition|mouseScrollDelta|touches|touchCount|anyKey\w*|inputString|acceleration)\b", line) \
                    and "ENABLE_LEGACY_INPUT_MANAGER" not in symbols_in(conds):
                fail("input", "%s uses the legacy Input class outside #if ENABLE_LEGACY_INPUT_MANAGER: it throws on every call when only the Input System is active (use ByocInput)" % where)
            for t, mod in TYPE_MODULES.items():
                if mod not in deps and re.search(r"(?<![\w.])%s\b" % re.escape(t), line):
                    if re.search(r"(?<![\w.])(?:UnityEngine\.|UnityEditor\.)?%s\b" % re.escape(t), line):
                        fail("modules", "%s uses %s: package.json must depend on the built-in module %s" % (where, t, mod), (path, t))


# (what triggers the rule, what the same file must also contain, why)
USAGE_RULES = [
    # (a camera rendering into a texture, like the editor's offscreen stage, is not the headset's)
    (r"\.fieldOfView\s*=(?!=)", r"ByocXR\.DrivesCamera|\.stereoEnabled|XRSettings\.|\.targetTexture\s*=(?!=)",
     "sets a camera's fieldOfView without asking whether an XR device drives that camera (ByocXR.DrivesCamera): the headset owns it"),
    (r"new\s+(?:GLTFast\.)?GltfImport\s*\(", r"\.Dispose\s*\(",
     "creates a glTFast GltfImport and never disposes it: its meshes, materials and textures leak"),
    (r"\bApplyHeadRotation\s*\(\s*\w+\.HeadRotation", r"ByocXR\.IsHeadsetActive|XRSettings\.isDeviceActive",
     "turns the head bone every frame without asking whether an XR headset (or IK) drives the head"),
]


def check_usage(pkg):
    for path in cs_files(pkg):
        code = strip_code(open(path, encoding="utf-8").read())
        for trigger, required, why in USAGE_RULES:
            m = re.search(trigger, code)
            if m and not re.search(required, code):
                fail("usage", "%s:%d %s" % (rel(pkg, path), code.count("\n", 0, m.start()) + 1, why))


def check_deps(pkg, manifest, asmdefs):
    samples = [os.path.normpath(os.path.join(pkg, s.get("path", ""))) for s in manifest.get("samples", [])]
    for dep in manifest.get("dependencies", {}):
        if dep.startswith("com.unity.modules."):
            continue
        assemblies = [a for a, pk in PACKAGE_ASSEMBLIES.items() if dep in pk]
        users = [p for p, a in asmdefs.items() if set(a.get("references", [])) & set(assemblies)]
        outside = [p for p in users if not any(os.path.normpath(p).startswith(s + os.sep) for s in samples)]
        if not outside:
            fail("deps", "package.json depends on %s, but %s: make it optional (versionDefines in the asmdef that uses it) so it cannot clash with a project's own copy" %
                 (dep, ("only a sample uses it (%s)" % ", ".join(rel(pkg, p) for p in users)) if users else "no assembly of the package references it"))


VERSION_EXPR = re.compile(r"^(|\d+(\.\d+){0,2}([-.][\w.]+)?|[\[(]\s*(\d+(\.\d+){0,2}([-.][\w.]+)?)?\s*,\s*(\d+(\.\d+){0,2}([-.][\w.]+)?)?\s*[\])])$")


def check_asmdefs(pkg, manifest, asmdefs):
    deps = set(manifest.get("dependencies", {}))
    names = {a.get("name"): p for p, a in asmdefs.items()}
    readme = ""
    rp = os.path.join(pkg, "README.md")
    if os.path.exists(rp):
        readme = open(rp, encoding="utf-8").read()
    for p, a in asmdefs.items():
        r = rel(pkg, p)
        vdefs = a.get("versionDefines", [])
        constraints = set(a.get("defineConstraints", []))
        src = ""
        for f in cs_files(os.path.dirname(p)):
            if owning_asmdef(f, asmdefs) == p:
                src += open(f, encoding="utf-8").read() + "\n"
        src_symbols = set()
        for line in strip_code(src).split("\n"):
            m = re.match(r"\s*#\s*(?:if|elif)\b(.*)", line)
            if m:
                src_symbols |= symbols_in([m.group(1)])
        for v in vdefs:
            name, expr, define = v.get("name", ""), v.get("expression", ""), v.get("define", "")
            known = name in deps or name == "Unity" or name.startswith("com.unity.modules.") or any(name in pk for pk in PACKAGE_ASSEMBLIES.values())
            if not known:
                fail("asmdef", "%s: versionDefines names %s, which is neither a dependency nor a known optional package" % (r, name or "(nothing)"))
            if not VERSION_EXPR.match(expr.strip()):
                fail("asmdef", "%s: versionDefines %s has an invalid expression %r" % (r, name, expr))
            if not re.match(r"^[A-Za-z_]\w*$", define):
                fail("asmdef", "%s: versionDefines %s defines %r, not a symbol" % (r, name, define))
            elif define not in constraints and not any(define in c for c in constraints) and define not in src_symbols:
                fail("asmdef", "%s: versionDefines symbol %s is used by neither defineConstraints nor an #if of its scripts" % (r, define))
        for ref in a.get("references", []):
            if ref.startswith("GUID:"):
                fail("asmdef", "%s: reference %s by GUID cannot be checked (and breaks when the GUID changes): reference by name" % (r, ref))
            elif ref in names:
                continue
            elif ref in TEST_RUNNER_ASSEMBLIES:
                if "UNITY_INCLUDE_TESTS" not in constraints:
                    fail("asmdef", "%s references %s without the UNITY_INCLUDE_TESTS define constraint" % (r, ref))
            elif ref in PACKAGE_ASSEMBLIES:
                packages = PACKAGE_ASSEMBLIES[ref]
                if any(pk in deps for pk in packages):
                    continue
                guards = version_define_symbols(a, packages)
                if not guards:
                    fail("asmdef", "%s references %s, whose package (%s) is not a dependency, and has no versionDefines for it" % (r, ref, " or ".join(packages)))
            else:
                fail("asmdef", "%s references %s, which is not an assembly of this package or of a known package" % (r, ref))
        refs = set(a.get("references", [])) | set(a.get("precompiledReferences", []))
        is_test = bool(refs & TEST_RUNNER_ASSEMBLIES) or "nunit.framework.dll" in refs
        if is_test and "EditMode" in readme and a.get("includePlatforms") != ["Editor"]:
            fail("asmdef", "%s is a test assembly with includePlatforms %s: Unity lists it under PlayMode, the README says EditMode (set [\"Editor\"])" % (r, a.get("includePlatforms")))


def exported_symbols(lib):
    try:
        out = subprocess.run(["nm", "-D", "--defined-only", lib], check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        fail("dllimport", "cannot read the export table of %s: %s" % (lib, e))
        return None
    return {l.split()[-1] for l in out.splitlines() if l.strip() and l.split()[-2:-1] and l.split()[-2] in "TtWwDdBbRrVviI"}


def check_dllimports(pkg, lib):
    exports = exported_symbols(lib)
    if exports is None:
        return
    count = 0
    for path in cs_files(pkg):
        r = rel(pkg, path)
        if r.startswith("Tests" + os.sep) or r.startswith("Samples~"):
            continue  # the shipped scripts only
        text = strip_code(open(path, encoding="utf-8").read())
        for m in re.finditer(r"\[\s*DllImport\s*\(([^\]]*)\)\s*\]\s*(?:\[[^\]]*\]\s*)*((?:\w+\s+)+)(\w+)\s*\(", text):
            args, name = m.group(1), m.group(3)
            ep = re.search(r"EntryPoint\s*=\s*\"?(\w+)", args)
            symbol = ep.group(1) if ep else name
            count += 1
            if symbol not in exports:
                line = text.count("\n", 0, m.start()) + 1
                fail("dllimport", "%s:%d declares %s, which %s does not export (with DllImport(\"__Internal\") an IL2CPP build fails to link on it)" %
                     (r, line, symbol, os.path.basename(lib)))
    if count == 0:
        fail("dllimport", "found no DllImport declarations under %s" % pkg)
    return count


def check_samples(pkg, manifest):
    for s in manifest.get("samples", []):
        p = s.get("path", "")
        full = os.path.normpath(os.path.join(pkg, p))
        if not p or not full.startswith(os.path.normpath(pkg) + os.sep):
            fail("samples", "sample %r: path %r leaves the package folder" % (s.get("displayName"), p))
        elif not os.path.isdir(full):
            fail("samples", "sample %r: %s is not a folder of the package (Package Manager lists it, then cannot import it)" % (s.get("displayName"), p))
        elif not any(files for _, _, files in os.walk(full)):
            fail("samples", "sample %r: %s is empty" % (s.get("displayName"), p))


def parse_plugin_meta(path):
    """{'Editor: Editor': (enabled, settings), 'Standalone: Linux64': ...} of a PluginImporter .meta."""
    text = open(path, encoding="utf-8").read()
    if "PluginImporter:" not in text:
        return None
    entries = {}
    blocks = re.split(r"\n  - first:\n", text.split("platformData:", 1)[-1])
    for b in blocks[1:]:
        m = re.match(r"\s+(\S*?):\s*(\S*)\s*\n", b)
        if not m:
            continue
        key = "%s: %s" % (m.group(1), m.group(2)) if m.group(2) else m.group(1)
        en = re.search(r"\n\s+enabled:\s*(\d)", b)
        settings = dict(re.findall(r"\n\s{8}([A-Za-z][\w ]*?):\s*(.*)", b))
        entries[key] = (en is not None and en.group(1) == "1", {k: v.strip() for k, v in settings.items()})
    return entries


def file_format(path):
    with open(path, "rb") as f:
        head = f.read(64)
    if head[:4] == b"\x7fELF" and len(head) >= 20:
        machine = int.from_bytes(head[18:20], "little")
        return {62: "elf-x86_64", 183: "elf-aarch64"}.get(machine, "elf-%d" % machine)
    if head[:2] == b"MZ":
        return "pe"
    if head[:4] in (b"\xca\xfe\xba\xbe", b"\xcf\xfa\xed\xfe", b"\xce\xfa\xed\xfe"):
        return "macho"
    if head[:8] == b"!<arch>\n":
        return "ar"
    return "unknown"


def check_plugins(pkg, required, plugins_dir=None):
    """plugins_dir: check only this folder, as if it were the package's Plugins/ (a project's
    Assets/Plugins/BYOC)."""
    found = {}  # platform -> files present
    enabled_names = {}  # (target, filename) -> [paths]
    walk_root = plugins_dir or pkg
    for d, dirs, files in os.walk(walk_root):
        dirs[:] = [x for x in dirs if not x.startswith(".") and not x.endswith("~")]
        for f in files:
            if not f.endswith(NATIVE_EXT):
                continue
            p = os.path.join(d, f)
            r = ("Plugins/" + rel(plugins_dir, p) if plugins_dir else rel(pkg, p)).replace(os.sep, "/")
            plat = next((k for k, v in PLATFORMS.items() if os.path.dirname(r) == v["folder"]), None)
            if plat is None:
                fail("plugins", "%s: a native library outside the known Plugins/ folders (%s)" % (r, ", ".join(v["folder"] for v in PLATFORMS.values())))
                continue
            spec = PLATFORMS[plat]
            found.setdefault(plat, set()).add(f)
            fmt = file_format(p)
            if fmt != spec["format"]:
                fail("plugins", "%s is %s, not a %s library (%s)" % (r, fmt, spec["format"], plat))
            meta = p + ".meta"
            if not os.path.exists(meta):
                fail("plugins", "%s has no .meta: Unity would import it with default settings (every platform)" % r)
                continue
            e = parse_plugin_meta(meta)
            if e is None:
                fail("plugins", "%s.meta is not a PluginImporter .meta" % r)
                continue
            any_settings = e.get(": Any", e.get("Any", (False, {})))
            if any_settings[0]:
                fail("plugins", "%s.meta enables the plugin for Any platform" % r)
            ed = e.get("Editor: Editor", (False, {}))
            if spec["editor"]:
                os_, cpu = spec["editor"]
                if not ed[0] or ed[1].get("OS") != os_ or ed[1].get("CPU") != cpu:
                    fail("plugins", "%s.meta: the Editor entry must be enabled with OS %s, CPU %s (is %s)" % (r, os_, cpu, ed))
            elif ed[0]:
                fail("plugins", "%s.meta enables a %s library for the Editor" % (r, plat))
            if ed[0]:
                enabled_names.setdefault(("Editor " + ed[1].get("OS", "?"), f), []).append(r)
            for target in ALL_TARGETS:
                en, st = e.get(target, (False, {}))
                if en:
                    enabled_names.setdefault((target, f), []).append(r)
                if target in spec["enable"]:
                    want = spec["enable"][target]
                    if not en or st.get("CPU") != want:
                        fail("plugins", "%s.meta: %s must be enabled with CPU %s (is %s)" % (r, target, want, (en, st)))
                elif en:
                    fail("plugins", "%s.meta: a %s library must not be enabled for %s" % (r, plat, target))
            if plat == "ios" and not plugins_dir and "__Internal" not in open(os.path.join(pkg, "Runtime", "Interop", "ByocNative.cs"), encoding="utf-8").read():
                fail("plugins", "an iOS static library needs DllImport(\"__Internal\") in ByocNative.cs")
    for (target, f), paths in enabled_names.items():
        if len(paths) > 1:
            fail("plugins", "%s: %d plugins named %s are enabled (%s): Unity refuses to build" % (target, len(paths), f, ", ".join(paths)))
    pj = os.path.join(plugins_dir or os.path.join(pkg, "Plugins"), "platforms.json")
    listed = []
    if os.path.exists(pj):
        try:
            listed = json.load(open(pj, encoding="utf-8")).get("included", [])
        except ValueError as e:
            fail("plugins", "Plugins/platforms.json is not valid JSON: %s" % e)
    for plat in listed:
        if plat not in PLATFORMS:
            fail("plugins", "Plugins/platforms.json lists unknown platform %s" % plat)
            continue
        missing = [f for f in PLATFORMS[plat]["files"] if f not in found.get(plat, set())]
        if missing:
            fail("plugins", "Plugins/platforms.json lists %s, but %s/%s is missing" % (plat, PLATFORMS[plat]["folder"], ", ".join(missing)))
    for plat in found:
        if os.path.exists(pj) and plat not in listed:
            fail("plugins", "%s libraries are in the package but Plugins/platforms.json does not list %s" % (plat, plat))
    for plat in required:
        if plat not in PLATFORMS:
            fail("plugins", "--require-platforms: unknown platform %s (known: %s)" % (plat, ", ".join(PLATFORMS)))
        else:
            missing = [f for f in PLATFORMS[plat]["files"] if f not in found.get(plat, set())]
            if missing:
                fail("plugins", "required platform %s: %s missing under %s" % (plat, ", ".join(missing), PLATFORMS[plat]["folder"]))
    return sorted(found)


def main(argv):
    args = argv[1:]
    lib, required = None, []
    pkg = None
    plugins_dir = None
    while args:
        a = args.pop(0)
        if a == "--plugins-dir":
            plugins_dir = os.path.abspath(args.pop(0))
        elif a == "--lib":
            lib = args.pop(0)
        elif a == "--require-platforms":
            required = [p for p in args.pop(0).split(",") if p]
        elif pkg is None:
            pkg = a
        else:
            print("usage: unity_static_check.py PACKAGE_DIR [--lib LIBBYOC] [--require-platforms P,...] | --plugins-dir DIR [--require-platforms P,...]", file=sys.stderr)
            return 2
    if plugins_dir is not None and pkg is None:
        plats = check_plugins(None, required, plugins_dir)
        if failures:
            print("unity_static_check: %d problem(s) in %s" % (len(failures), plugins_dir))
            return 1
        print("unity_static_check: OK: plugins in %s: %s" % (plugins_dir, ", ".join(plats) or "none"))
        return 0
    if pkg is None:
        print("usage: unity_static_check.py PACKAGE_DIR [--lib LIBBYOC] [--require-platforms P,...] | --plugins-dir DIR [--require-platforms P,...]", file=sys.stderr)
        return 2
    pkg = os.path.abspath(pkg)
    try:
        manifest = json.load(open(os.path.join(pkg, "package.json"), encoding="utf-8"))
    except (OSError, ValueError) as e:
        fail("samples", "package.json: %s" % e)
        return 1
    asmdefs = find_asmdefs(pkg)
    check_modules(pkg, manifest, asmdefs)
    check_usage(pkg)
    check_deps(pkg, manifest, asmdefs)
    check_asmdefs(pkg, manifest, asmdefs)
    n = check_dllimports(pkg, lib) if lib else None
    check_samples(pkg, manifest)
    plats = check_plugins(pkg, required)
    if failures:
        print("unity_static_check: %d problem(s) in %s" % (len(failures), pkg))
        return 1
    print("unity_static_check: OK: %s (%d asmdefs, %d module dependencies, %s, %d sample(s), plugins: %s)" % (
        pkg, len(asmdefs), sum(1 for d in manifest.get("dependencies", {}) if d.startswith("com.unity.modules.")),
        ("%d DllImports exported by %s" % (n, os.path.basename(lib))) if lib else "DllImports not checked (no --lib)",
        len(manifest.get("samples", [])), ", ".join(plats) or "none"))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
