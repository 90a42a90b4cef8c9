#!/usr/bin/env bash
# Shows that every check of tools/unity_static_check.py catches the defect it exists for: each
# case copies unity/ to a temporary folder, puts back one defect the package once had (or
# could get), and expects the check to fail naming it. Then packages fake libraries of all five
# platforms with tools/unity_package.sh and expects the unpacked tarball to pass, and a partial
# platform to be left out. Finally, when the clone has the commit before the checks existed,
# that package must fail too.
#
#   tools/unity_static_check_test.sh LIBBYOC      (the release libbyoc.so, for the nm check)
set -euo pipefail
[ $# -eq 1 ] || { echo "usage: tools/unity_static_check_test.sh LIBBYOC" >&2; exit 2; }
LIB="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
CHECK=(python3 "$ROOT/tools/unity_static_check.py")
WORK="$(mktemp -d "${TMPDIR:-/tmp}/byoc_static_test.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
passed=0
die() { echo "unity_static_check_test: FAILED: $*" >&2; exit 1; }

fresh() { rm -rf "$WORK/pkg"; cp -R "$ROOT/unity" "$WORK/pkg"; }
json_edit() { # FILE PYTHON-EXPRESSION-ON-d
  python3 - "$1" "$2" <<'PY'
import json, sys, collections
d = json.load(open(sys.argv[1]), object_pairs_hook=collections.OrderedDict)
exec(sys.argv[2])
json.dump(d, open(sys.argv[1], "w"), indent=4)
PY
}
expect_fail() { # NAME PATTERN [extra check args]
  local name="$1" pattern="$2"; shift 2
  local out
  if out="$("${CHECK[@]}" "$WORK/pkg" --lib "$LIB" "$@" 2>&1)"; then
    echo "$out"; die "$name: the check passed on a package with the defect"
  fi
  if ! grep -qE -- "$pattern" <<<"$out"; then
    echo "$out"; die "$name: the check failed, but not with /$pattern/"
  fi
  echo "unity_static_check_test: ok: $name -> $(grep -E -- "$pattern" <<<"$out" | head -1 | sed 's/^unity_static_check: FAILED //')"
  passed=$((passed + 1))
}

# the package as it is passes (each case below differs from it by one defect)
fresh
"${CHECK[@]}" "$WORK/pkg" --lib "$LIB" >/dev/null || { "${CHECK[@]}" "$WORK/pkg" --lib "$LIB"; die "the unmodified package fails"; }

fresh; json_edit "$WORK/pkg/package.json" 'del d["dependencies"]["com.unity.modules.video"]'
expect_fail "a module the code uses is not declared (UnityEngine.Video)" '\[modules\] .*UnityEngine\.Video.*com\.unity\.modules\.video'
fresh; json_edit "$WORK/pkg/package.json" 'del d["dependencies"]["com.unity.modules.imgui"]'
expect_fail "IMGUI types of the root namespace need their module" '\[modules\] .*(GUILayout|GUI|GUIContent|OnGUI).*com\.unity\.modules\.imgui'
fresh; json_edit "$WORK/pkg/package.json" 'del d["dependencies"]["com.unity.modules.audio"]'
expect_fail "WebCamTexture is in the audio module" '\[modules\] .*WebCamTexture.*com\.unity\.modules\.audio'
fresh; sed -i 's|^#if BYOC_INPUT_SYSTEM && ENABLE_INPUT_SYSTEM$|#if true|' "$WORK/pkg/Runtime/ByocInput.cs"
expect_fail "an optional package's namespace outside #if of its versionDefines symbol" '\[modules\] Runtime/ByocInput\.cs:[0-9]+ uses UnityEngine\.InputSystem'
fresh; sed -i 's/ByocInput\.GetKeyDown(calibrateKey)/Input.GetKeyDown(calibrateKey)/' "$WORK/pkg/Runtime/FaceAnimator.cs"
expect_fail "the legacy Input class outside #if ENABLE_LEGACY_INPUT_MANAGER (threw every frame with the Input System)" '\[input\] Runtime/FaceAnimator\.cs:[0-9]+ uses the legacy Input class'
fresh; sed -i 's/if (ByocXR.DrivesCamera(cam))/if (false)/' "$WORK/pkg/Samples~/FaceDemo/FaceDemoSetup.cs"
expect_fail "the sample setting fieldOfView on a camera an XR headset drives" '\[usage\] Samples~/FaceDemo/FaceDemoSetup\.cs:[0-9]+ sets a camera.s fieldOfView'
fresh; sed -i '/_gltf.Dispose()/d' "$WORK/pkg/Samples~/FaceDemo/FaceDemoSetup.cs"
expect_fail "a GltfImport never disposed" '\[usage\] Samples~/FaceDemo/FaceDemoSetup\.cs:[0-9]+ creates a glTFast GltfImport and never disposes it'
fresh; sed -i 's/ByocXR.IsHeadsetActive/false/' "$WORK/pkg/Runtime/BlendshapeDriver.cs"
expect_fail "driveHead fighting the headset in XR" '\[usage\] Runtime/BlendshapeDriver\.cs:[0-9]+ turns the head bone'
fresh; json_edit "$WORK/pkg/package.json" 'd["dependencies"]["com.unity.cloud.gltfast"] = "6.0.1"'
expect_fail "a hard dependency only the sample needs (glTFast)" '\[deps\] .*com\.unity\.cloud\.gltfast.*only a sample'
fresh; json_edit "$WORK/pkg/Samples~/FaceDemo/Byoc.Samples.FaceDemo.asmdef" 'd["versionDefines"] = []'
expect_fail "a reference to an optional package's assembly without versionDefines" '\[asmdef\] Samples~/FaceDemo/Byoc\.Samples\.FaceDemo\.asmdef references glTFast'
fresh; json_edit "$WORK/pkg/Runtime/Byoc.Runtime.asmdef" 'd["references"].append("Unity.Nonexistent")'
expect_fail "a reference that resolves to nothing" '\[asmdef\] Runtime/Byoc\.Runtime\.asmdef references Unity\.Nonexistent'
fresh; json_edit "$WORK/pkg/Runtime/Byoc.Runtime.asmdef" 'd["versionDefines"][0]["name"] = "com.example.nothing"'
expect_fail "versionDefines of an unknown package" '\[asmdef\] .*versionDefines names com\.example\.nothing'
fresh; json_edit "$WORK/pkg/Runtime/Byoc.Runtime.asmdef" 'd["versionDefines"][0]["expression"] = "one point oh"'
expect_fail "versionDefines with an invalid expression" '\[asmdef\] .*invalid expression'
fresh; json_edit "$WORK/pkg/Runtime/Byoc.Runtime.asmdef" 'd["versionDefines"][0]["define"] = "BYOC_NOT_USED"'
expect_fail "a versionDefines symbol nothing uses" '\[asmdef\] .*BYOC_NOT_USED is used by neither'
fresh; json_edit "$WORK/pkg/Tests/Runtime/Byoc.Runtime.Tests.asmdef" 'd["includePlatforms"] = []'
expect_fail "a test assembly Unity shows under PlayMode (the README says EditMode)" '\[asmdef\] Tests/Runtime/Byoc\.Runtime\.Tests\.asmdef is a test assembly'
fresh; python3 - "$WORK/pkg/Runtime/Interop/ByocNative.cs" <<'PY'
import sys
p = sys.argv[1]; s = open(p).read()
anchor = "        // ---- adapter"
s = s.replace(anchor, "        [DllImport(Lib, CallingConvention = Cdecl, ExactSpelling = true)]\n        public static extern ByocStatus byoc_debug_panic();\n\n" + anchor, 1)
open(p, "w").write(s)
PY
expect_fail "a DllImport the release library does not export (byoc_debug_panic)" '\[dllimport\] Runtime/Interop/ByocNative\.cs:[0-9]+ declares byoc_debug_panic'
fresh; rm -rf "$WORK/pkg/Samples~"
expect_fail "the sample path is not inside the package (it was in the repository's Samples~/)" "\[samples\] sample 'Face Demo': Samples~/FaceDemo is not a folder of the package"

# plugins
elf_aarch64() { printf '\177ELF\002\001\001\000\000\000\000\000\000\000\000\000\003\000\267\000' > "$1"; head -c 4096 /dev/zero >> "$1"; }
fake() { # PLATFORM FILE
  case "$1" in
    linux-x86_64) cp "$LIB" "$2" ;;
    android-arm64-v8a) elf_aarch64 "$2" ;;
    windows-x86_64) { printf 'MZ'; head -c 4096 /dev/zero; } > "$2" ;;
    macos-universal) { printf '\312\376\272\276'; head -c 4096 /dev/zero; } > "$2" ;;
    ios) { printf '!<arch>\n'; head -c 4096 /dev/zero; } > "$2" ;;
  esac
}
meta() { bash "$ROOT/tools/unity_plugin_meta.sh" "$1" "$2" "test/$2"; }
fresh; mkdir -p "$WORK/pkg/Plugins/Linux/x86_64"; fake linux-x86_64 "$WORK/pkg/Plugins/Linux/x86_64/libbyoc.so"
expect_fail "a native library without a .meta" '\[plugins\] Plugins/Linux/x86_64/libbyoc\.so has no \.meta'
meta android-arm64-v8a "$WORK/pkg/Plugins/Linux/x86_64/libbyoc.so"
expect_fail "a Linux library whose .meta enables Android" '\[plugins\] .*Linux/x86_64/libbyoc\.so\.meta: a linux-x86_64 library must not be enabled for Android'
fresh; mkdir -p "$WORK/pkg/Plugins/Windows/x86_64"; fake linux-x86_64 "$WORK/pkg/Plugins/Windows/x86_64/byoc.dll"; meta windows-x86_64 "$WORK/pkg/Plugins/Windows/x86_64/byoc.dll"
expect_fail "a Linux build put in the Windows folder" '\[plugins\] Plugins/Windows/x86_64/byoc\.dll is elf-x86_64, not a pe library'
fresh; mkdir -p "$WORK/pkg/Plugins/Linux/x86_64" "$WORK/pkg/Plugins/Android/arm64-v8a"
fake linux-x86_64 "$WORK/pkg/Plugins/Linux/x86_64/libbyoc.so"; meta linux-x86_64 "$WORK/pkg/Plugins/Linux/x86_64/libbyoc.so"
fake android-arm64-v8a "$WORK/pkg/Plugins/Android/arm64-v8a/libbyoc.so"; meta linux-x86_64 "$WORK/pkg/Plugins/Android/arm64-v8a/libbyoc.so"
expect_fail "two libbyoc.so enabled for the same target" '\[plugins\] Standalone: Linux64: 2 plugins named libbyoc\.so are enabled'
fresh; mkdir -p "$WORK/pkg/Plugins/Linux/x86_64"
for f in libbyoc.so libonnxruntime.so; do fake linux-x86_64 "$WORK/pkg/Plugins/Linux/x86_64/$f"; meta linux-x86_64 "$WORK/pkg/Plugins/Linux/x86_64/$f"; done
printf '{"included": ["linux-x86_64", "windows-x86_64"], "missing": {}}\n' > "$WORK/pkg/Plugins/platforms.json"
expect_fail "platforms.json lists a platform whose files are missing" '\[plugins\] Plugins/platforms\.json lists windows-x86_64, but Plugins/Windows/x86_64/byoc\.dll, onnxruntime\.dll is missing'
rm "$WORK/pkg/Plugins/platforms.json"
expect_fail "a required platform that is not there" '\[plugins\] required platform ios: libbyoc\.a missing' --require-platforms linux-x86_64,ios

# every platform, assembled by tools/unity_package.sh from fake per-platform builds: the
# unpacked tarball passes every check with all five required
N="$WORK/native"; H="$WORK/home"
mkdir -p "$H/models"
for m in face_blendshapes face_detector face_landmark iris_landmark; do echo fake > "$H/models/$m.onnx"; done
echo '{"stamp": "test"}' > "$H/manifest.json"; echo '{}' > "$H/face_indices.json"
for p in linux-x86_64 windows-x86_64 macos-universal android-arm64-v8a ios; do mkdir -p "$N/$p"; done
fake linux-x86_64 "$N/linux-x86_64/libbyoc.so"; fake linux-x86_64 "$N/linux-x86_64/libonnxruntime.so"
fake windows-x86_64 "$N/windows-x86_64/byoc.dll"; fake windows-x86_64 "$N/windows-x86_64/onnxruntime.dll"; fake windows-x86_64 "$N/windows-x86_64/onnxruntime_providers_shared.dll"
fake macos-universal "$N/macos-universal/libbyoc.dylib"; fake macos-universal "$N/macos-universal/libonnxruntime.dylib"
fake android-arm64-v8a "$N/android-arm64-v8a/libbyoc.so"; fake android-arm64-v8a "$N/android-arm64-v8a/libonnxruntime.so"
fake ios "$N/ios/libbyoc.a"
ALL=linux-x86_64,windows-x86_64,macos-universal,android-arm64-v8a,ios
REQUIRE_PLATFORMS=all bash "$ROOT/tools/unity_package.sh" "$WORK/out" "$N" "$H" "$WORK/no_adapter.byoc" > "$WORK/package.log" 2>&1 \
  || { cat "$WORK/package.log"; die "tools/unity_package.sh with all five platforms failed"; }
mkdir -p "$WORK/unpacked"; tar xzf "$WORK"/out/*.tgz -C "$WORK/unpacked"
"${CHECK[@]}" "$WORK/unpacked/package" --lib "$LIB" --require-platforms "$ALL" > "$WORK/unpacked.log" 2>&1 || { cat "$WORK/unpacked.log"; die "the unpacked five-platform package fails the static checks"; }
bash "$ROOT/tools/unity_meta.sh" --check "$WORK/unpacked/package" >/dev/null || die "the unpacked package has missing .meta files"
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); assert d["included"]==sys.argv[2].split(","), d' "$WORK/unpacked/package/Plugins/platforms.json" "$ALL" || die "platforms.json does not list all five"
echo "unity_static_check_test: ok: five platforms packaged from fake builds: $(tail -1 "$WORK/unpacked.log" | sed 's/^unity_static_check: //')"
passed=$((passed + 1))
# a half-built platform is left out and reported, never shipped
rm "$N/windows-x86_64/byoc.dll"
bash "$ROOT/tools/unity_package.sh" "$WORK/out2" "$N" "$H" "$WORK/no_adapter.byoc" > "$WORK/package2.log" 2>&1 || { cat "$WORK/package2.log"; die "unity_package.sh failed with windows incomplete"; }
grep -q 'MISSING windows-x86_64: incomplete, left out: .* not byoc.dll' "$WORK/package2.log" || { cat "$WORK/package2.log"; die "the incomplete Windows build was not reported"; }
[ ! -e "$WORK/out2/com.byoc.facial-animation/Plugins/Windows" ] || die "the incomplete Windows build was shipped"
if REQUIRE_PLATFORMS=windows-x86_64 bash "$ROOT/tools/unity_package.sh" "$WORK/out3" "$N" "$H" "$WORK/no_adapter.byoc" > "$WORK/package3.log" 2>&1; then die "REQUIRE_PLATFORMS=windows-x86_64 passed without byoc.dll"; fi
echo "unity_static_check_test: ok: an incomplete platform is reported and left out (and fails REQUIRE_PLATFORMS)"
passed=$((passed + 1))

# the package before these checks existed (when this clone has that commit)
OLD=6e1172c
if git -C "$ROOT" rev-parse -q --verify "$OLD^{commit}" >/dev/null 2>&1; then
  rm -rf "$WORK/old" && mkdir -p "$WORK/old"
  git -C "$ROOT" archive "$OLD" unity | tar x -C "$WORK/old"
  rm -rf "$WORK/pkg" && mv "$WORK/old/unity" "$WORK/pkg"
  out="$("${CHECK[@]}" "$WORK/pkg" --lib "$LIB" 2>&1 || true)"
  for c in modules input deps asmdef dllimport samples; do
    grep -q "FAILED \[$c\]" <<<"$out" || { echo "$out"; die "the package of $OLD passes the [$c] check"; }
  done
  echo "unity_static_check_test: ok: the package of $OLD fails [modules] [input] [deps] [asmdef] [dllimport] [samples] ($(grep -c FAILED <<<"$out") problems)"
  passed=$((passed + 1))
  # its sample (then outside the package), put where Package Manager would have needed it
  fresh; rm -rf "$WORK/pkg/Samples~/FaceDemo"; mkdir -p "$WORK/old2"
  git -C "$ROOT" archive "$OLD" Samples~/FaceDemo | tar x -C "$WORK/old2"
  mv "$WORK/old2/Samples~/FaceDemo" "$WORK/pkg/Samples~/FaceDemo"
  out="$("${CHECK[@]}" "$WORK/pkg" --lib "$LIB" 2>&1 || true)"
  for w in "sets a camera.s fieldOfView" "never disposes it" "\\[modules\\] Samples~/FaceDemo/FaceDemoSetup.cs:[0-9]+ uses (OnGUI|GUI|GUILayout)|\\[asmdef\\] Samples~/FaceDemo/Byoc.Samples.FaceDemo.asmdef references glTFast"; do
    grep -qE "$w" <<<"$out" || { echo "$out"; die "the sample of $OLD passes: /$w/"; }
  done
  echo "unity_static_check_test: ok: the sample of $OLD fails [usage] (fieldOfView in XR, GltfImport not disposed) and its glTFast reference"
  passed=$((passed + 1))
else
  echo "unity_static_check_test: commit $OLD is not in this clone: the historical package was not checked (the cases above cover each of its defects)"
fi
echo "unity_static_check_test: $passed cases, each caught"
