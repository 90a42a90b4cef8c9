#!/usr/bin/env bash
# Checks the Unity package without Unity, with Mono:
#   (a) compiles unity/Runtime/Interop (no UnityEngine) into Byoc.Interop.dll;
#   (b) compiles tests/unity/InteropTests.cs and runs it with mono against the real libbyoc
#       (twice: with BYOC_HOME as given, and in the package's layout: ONNX Runtime next to
#       libbyoc, models in a folder without lib/, no BYOC_HOME); then, with DEBUG_LIB_PATH,
#       the panic-boundary test against that test-exports build;
#   (c) compiles every Unity-facing script (Runtime for players / the Editor / Android / iOS,
#       with the legacy Input Manager, the Input System or both; Editor; the Face Demo sample
#       with and without glTFast; unity/Tests; the README's C# blocks; a [Preserve] probe)
#       against tests/unity/UnityStandIn, a compile-only stand-in of the UnityEngine /
#       UnityEditor API -- once as Unity 2021.3, once as 2023.1+ where obsolete members are
#       errors; then runs tests/unity/RuntimeLogicTests.cs (the Unity-free logic) with mono;
#   (d) package metadata and static checks: JSON files parse, every asset has its .meta,
#       tools/unity_static_check.py (modules, asmdefs, DllImports against LIB_PATH's exports,
#       sample paths, plugin .meta settings) passes on unity/, and
#       tools/unity_static_check_test.sh shows each check failing on a copy of the package
#       with one of the defects it exists for; the core's onnx/runtime_windows.rs type-checks.
# C# is compiled as C# 7.2 (mcs -langversion:7.2 rejects C# 8 syntax), warnings are errors.
#
#   tools/unity_check.sh LIB_PATH BYOC_HOME ADAPTER_PATH PHOTO_PATH [DEBUG_LIB_PATH]
#
# LIB_PATH: libbyoc.so as the package ships it (cargo build --release; copied to a temporary
# folder first, it may be rebuilt meanwhile); DEBUG_LIB_PATH: the same library with the test
# export byoc_debug_panic (target/release/libbyoc_test_exports.so, from
# cargo build --release --workspace --exclude byoc-header), loaded as libbyoc.so;
# BYOC_HOME: the provisioned model folder (models/, lib/libonnxruntime.so, manifest.json);
# ADAPTER_PATH: a 52-blendshape ARKit adapter (.byoc); PHOTO_PATH: a raw picture with a face,
# a 12-byte header (uint32 LE width, height, stride) then RGB8 rows, top row first.
set -euo pipefail

fail() { echo "unity_check: FAILED: $*" >&2; exit 1; }
step() { echo; echo "== unity_check: $*"; }

[ $# -eq 4 ] || [ $# -eq 5 ] || { echo "usage: tools/unity_check.sh LIB_PATH BYOC_HOME ADAPTER_PATH PHOTO_PATH [DEBUG_LIB_PATH]" >&2; exit 2; }
abspath() { if [ -e "$1" ]; then (cd "$(dirname "$1")" && echo "$(pwd -P)/$(basename "$1")"); else echo "$1"; fi; }
LIB="$(abspath "$1")"; HOME_DIR="$(abspath "$2")"; ADAPTER="$(abspath "$3")"; PHOTO="$(abspath "$4")"
DEBUG_LIB=""; [ $# -eq 5 ] && DEBUG_LIB="$(abspath "$5")"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PKG="$ROOT/unity"
STANDIN="$ROOT/tests/unity/UnityStandIn"
SAMPLE="$PKG/Samples~/FaceDemo"

command -v mcs >/dev/null 2>&1 || fail "mcs (Mono C# compiler) is not installed: apt-get install mono-mcs mono-runtime"
command -v mono >/dev/null 2>&1 || fail "mono is not installed: apt-get install mono-mcs mono-runtime"
[ -f "$LIB" ] || fail "LIB_PATH $LIB: no such file (build it: cargo build --release)"
[ -z "$DEBUG_LIB" ] || [ -f "$DEBUG_LIB" ] || fail "DEBUG_LIB_PATH $DEBUG_LIB: no such file (build it: cargo build --release --workspace --exclude byoc-header)"
command -v nm >/dev/null 2>&1 || fail "nm (binutils) is not installed: apt-get install binutils"
if nm -D --defined-only "$LIB" | grep -qw byoc_debug_panic; then
  fail "LIB_PATH $LIB exports byoc_debug_panic: it is the test-exports build, not the library the package ships (cargo build --release)"
fi
[ -d "$HOME_DIR/models" ] && [ -f "$HOME_DIR/manifest.json" ] || fail "BYOC_HOME $HOME_DIR is not a provisioned model folder (models/ + manifest.json): run make models"
ORT="$HOME_DIR/lib/libonnxruntime.so"
[ -f "$ORT" ] || fail "no ONNX Runtime at $ORT: run make models"
[ -f "$ADAPTER" ] || fail "ADAPTER_PATH $ADAPTER: no such file (train it: byoc adapt --character Samples~/Characters/astronaut_arkit52.glb --out ...)"
[ -f "$PHOTO" ] || fail "PHOTO_PATH $PHOTO: no such file (raw RGB: 12-byte header, then rows)"
[ -f "$ROOT/include/byoc.h" ] || fail "include/byoc.h is missing"

WORK="$(mktemp -d "${TMPDIR:-/tmp}/byoc_unity_check.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
MCS=(mcs -langversion:7.2 -nologo -warn:4)
echo "unity_check: $(mcs --version | head -1); $(mono --version | head -1)"
echo "unity_check: working in $WORK"

# ---- (a) --------------------------------------------------------------------------------
step "(a) compile unity/Runtime/Interop (no UnityEngine) -> Byoc.Interop.dll"
if grep -nE '^\s*using\s+(UnityEngine|UnityEditor|Unity\.)' "$PKG"/Runtime/Interop/*.cs; then
  fail "the interop layer must not reference UnityEngine (lines above)"
fi
mkdir -p "$WORK/lib" "$WORK/bin"
cp "$LIB" "$WORK/lib/libbyoc.so"
"${MCS[@]}" -warnaserror+ -unsafe -target:library -out:"$WORK/bin/Byoc.Interop.dll" "$PKG"/Runtime/Interop/*.cs
echo "unity_check: Byoc.Interop.dll: $(ls "$PKG"/Runtime/Interop/*.cs | wc -l) files"

# ---- (b) --------------------------------------------------------------------------------
step "(b) compile tests/unity/InteropTests.cs and run it against $(basename "$LIB")"
"${MCS[@]}" -warnaserror+ -unsafe -target:exe -out:"$WORK/bin/InteropTests.exe" -r:"$WORK/bin/Byoc.Interop.dll" "$ROOT/tests/unity/InteropTests.cs"
# DllImport("byoc") -> one library for both assemblies that declare imports (dllmap), so the
# tests' DebugNative and the package's ByocNative share its state; LD_LIBRARY_PATH as a second way
dllmap() { # LIBRARY
  local a
  for a in Byoc.Interop.dll InteropTests.exe; do
    printf '<configuration>\n  <dllmap dll="byoc" target="%s" />\n</configuration>\n' "$1" > "$WORK/bin/$a.config"
  done
}
dllmap "$WORK/lib/libbyoc.so"
run_tests() { # LIBDIR HOME [extra args...]
  local libdir="$1" home="$2"; shift 2
  (cd "$WORK" && RUST_BACKTRACE=0 LD_LIBRARY_PATH="$libdir${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
    mono --debug "$WORK/bin/InteropTests.exe" --home "$home" --adapter "$ADAPTER" --photo "$PHOTO" \
      --header "$ROOT/include/byoc.h" --character "$ROOT/Samples~/Characters/astronaut_arkit52.glb" "$@")
}
mkdir -p "$WORK/tmp1"
BYOC_HOME="$HOME_DIR" run_tests "$WORK/lib" "$HOME_DIR" --tmp "$WORK/tmp1" --debug-exports no \
  || fail "interop tests failed (above)"

echo
echo "unity_check: again in the package's layout (ONNX Runtime next to libbyoc, models without lib/, no BYOC_HOME)"
mkdir -p "$WORK/plugin" "$WORK/Models~/models" "$WORK/tmp2"
cp "$WORK/lib/libbyoc.so" "$WORK/plugin/libbyoc.so"
cp -L "$ORT" "$WORK/plugin/libonnxruntime.so"
cp "$HOME_DIR"/models/*.onnx "$WORK/Models~/models/"
cp "$HOME_DIR/manifest.json" "$WORK/Models~/"
[ -f "$HOME_DIR/face_indices.json" ] && cp "$HOME_DIR/face_indices.json" "$WORK/Models~/"
dllmap "$WORK/plugin/libbyoc.so"
(unset BYOC_HOME BYOC_ORT_LIB; run_tests "$WORK/plugin" "$WORK/Models~" --tmp "$WORK/tmp2" \
  --only AbiVersionMatches,TrackerWithAdapterFindsTheFace,ClipFromAPicture) \
  || fail "interop tests in the package layout failed (above)"

if [ -n "$DEBUG_LIB" ]; then
  echo
  echo "unity_check: the panic boundary, against the test-exports build $DEBUG_LIB"
  mkdir -p "$WORK/debuglib" "$WORK/tmp3"
  cp "$DEBUG_LIB" "$WORK/debuglib/libbyoc.so"
  nm -D --defined-only "$WORK/debuglib/libbyoc.so" | grep -qw byoc_debug_panic \
    || fail "DEBUG_LIB_PATH $DEBUG_LIB does not export byoc_debug_panic: not the test-exports build"
  dllmap "$WORK/debuglib/libbyoc.so"
  BYOC_HOME="$HOME_DIR" run_tests "$WORK/debuglib" "$HOME_DIR" --tmp "$WORK/tmp3" --only AbiVersionMatches,PanicBoundary --debug-exports yes \
    || fail "the panic-boundary test against the test-exports build failed (above)"
else
  echo "unity_check: no DEBUG_LIB_PATH: the panic boundary was not exercised (make test passes the test-exports build)"
fi

# ---- (c) --------------------------------------------------------------------------------
step "(c) compile the Unity-facing scripts against tests/unity/UnityStandIn (compile check, not a Unity test)"
mapfile -t RUNTIME < <(find "$PKG/Runtime" -name '*.cs' -not -path '*/Interop/*' | sort)
mapfile -t EDITOR < <(find "$PKG/Editor" -name '*.cs' | sort)
compile() { # NAME DEFINES OUT REFS... -- FILES...
  local name="$1" defines="$2" out="$3"; shift 3
  local refs=() files=()
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do refs+=("-r:$1"); shift; done
  shift
  files=("$@")
  local d=()
  [ -n "$defines" ] && d=("-define:$defines")
  "${MCS[@]}" -warnaserror+ -unsafe -target:library "${d[@]}" -out:"$out" "${refs[@]}" "${files[@]}" \
    || fail "$name does not compile (defines: ${defines:-none})"
  echo "unity_check: $name: ${#files[@]} files compile (defines: ${defines:-none})"
}
standin() { # DIR DEFINES: the stand-in assemblies, as one Unity version
  local s="$1" d=(); [ -n "$2" ] && d=("-define:$2")
  mkdir -p "$s"
  "${MCS[@]}" -unsafe -nowarn:67,169,414,649 "${d[@]}" -target:library -out:"$s/UnityEngine.dll" "$STANDIN/UnityEngine.cs" "$STANDIN/UnityEngine.UIElements.cs"
  "${MCS[@]}" -nowarn:67,169,414,649 "${d[@]}" -target:library -out:"$s/UnityEditor.dll" -r:"$s/UnityEngine.dll" "$STANDIN/UnityEditor.cs"
  "${MCS[@]}" -target:library -out:"$s/glTFast.dll" -r:"$s/UnityEngine.dll" "$STANDIN/GLTFast.cs"
  "${MCS[@]}" -target:library -out:"$s/Unity.InputSystem.dll" -r:"$s/UnityEngine.dll" "$STANDIN/InputSystem.cs"
  "${MCS[@]}" -target:library -out:"$s/nunit.framework.dll" "$STANDIN/NUnit.cs"
}
# one Unity version: every assembly of the package, in each configuration that changes code
compile_all() { # LABEL STANDIN_DIR OUT_DIR VERSION_DEFINES
  local v="$1" S="$2" C="$3" V="$4"
  local I="$WORK/bin/Byoc.Interop.dll"
  mkdir -p "$C"/{player,editor,android,ios,inputsystem,both,sample}
  local legacy="ENABLE_LEGACY_INPUT_MANAGER${V:+;$V}" newinput="ENABLE_INPUT_SYSTEM;BYOC_INPUT_SYSTEM${V:+;$V}"
  compile "$v Runtime (player, legacy Input Manager)" "$legacy" "$C/player/Byoc.Runtime.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" "$I" -- "${RUNTIME[@]}"
  compile "$v Runtime (player, Input System only)" "$newinput" "$C/inputsystem/Byoc.Runtime.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" "$I" -- "${RUNTIME[@]}"
  compile "$v Runtime (player, both input handlers)" "$legacy;ENABLE_INPUT_SYSTEM;BYOC_INPUT_SYSTEM" "$C/both/Byoc.Runtime.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" "$I" -- "${RUNTIME[@]}"
  compile "$v Runtime (Editor)" "UNITY_EDITOR;$legacy" "$C/editor/Byoc.Runtime.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" "$I" -- "${RUNTIME[@]}"
  compile "$v Runtime (Android)" "UNITY_ANDROID;$newinput" "$C/android/Byoc.Runtime.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" "$I" -- "${RUNTIME[@]}"
  compile "$v Interop + Runtime (iOS, __Internal)" "UNITY_IOS;$legacy" "$C/ios/Byoc.All.dll" "$S/UnityEngine.dll" "$S/Unity.InputSystem.dll" -- "$PKG"/Runtime/Interop/*.cs "${RUNTIME[@]}"
  compile "$v Editor" "UNITY_EDITOR;$legacy" "$C/editor/Byoc.Editor.dll" "$S/UnityEngine.dll" "$S/UnityEditor.dll" "$I" "$C/editor/Byoc.Runtime.dll" -- "${EDITOR[@]}"
  compile "$v Sample FaceDemo (player, glTFast)" "BYOC_GLTFAST;$legacy" "$C/player/FaceDemo.dll" "$S/UnityEngine.dll" "$S/glTFast.dll" "$I" "$C/player/Byoc.Runtime.dll" -- "$SAMPLE"/*.cs
  compile "$v Sample FaceDemo (player, no glTFast)" "$newinput" "$C/sample/FaceDemo.dll" "$S/UnityEngine.dll" "$I" "$C/inputsystem/Byoc.Runtime.dll" -- "$SAMPLE"/*.cs
  compile "$v Sample FaceDemo (Editor, glTFast)" "UNITY_EDITOR;BYOC_GLTFAST;$legacy" "$C/editor/FaceDemo.dll" "$S/UnityEngine.dll" "$S/UnityEditor.dll" "$S/glTFast.dll" "$I" "$C/editor/Byoc.Runtime.dll" -- "$SAMPLE"/*.cs
  compile "$v Tests/Runtime (NUnit stand-in)" "UNITY_EDITOR;UNITY_INCLUDE_TESTS;$legacy" "$C/editor/Byoc.Runtime.Tests.dll" "$S/UnityEngine.dll" "$S/nunit.framework.dll" "$I" "$C/editor/Byoc.Runtime.dll" -- "$PKG"/Tests/Runtime/*.cs
  compile "$v Tests/Editor (NUnit stand-in)" "UNITY_EDITOR;UNITY_INCLUDE_TESTS;$legacy" "$C/editor/Byoc.Editor.Tests.dll" "$S/UnityEngine.dll" "$S/UnityEditor.dll" "$S/nunit.framework.dll" "$I" "$C/editor/Byoc.Runtime.dll" "$C/editor/Byoc.Editor.dll" -- "$PKG"/Tests/Editor/*.cs
  compile "$v a script using UnityEngine.Scripting's [Preserve] with the package's namespaces" "$legacy" "$C/player/PreserveProbe.dll" "$S/UnityEngine.dll" "$I" "$C/player/Byoc.Runtime.dll" -- "$ROOT/tests/unity/PreserveProbe.cs"
  # the README's C# blocks, each a whole file, as a user would paste them
  local n=0 md
  rm -rf "$C/readme"; mkdir -p "$C/readme"
  for md in "$PKG/README.md" "$SAMPLE/README.md"; do
    python3 - "$md" "$C/readme" <<'PY'
import re, sys, os
text = open(sys.argv[1], encoding="utf-8").read()
for i, m in enumerate(re.finditer(r"```(?:csharp|cs|c#)\n(.*?)```", text, re.S)):
    open(os.path.join(sys.argv[2], "%s_%d.cs" % (os.path.basename(os.path.dirname(sys.argv[1])), i)), "w").write(m.group(1))
PY
  done
  for f in "$C"/readme/*.cs; do
    [ -f "$f" ] || continue
    compile "$v README code block $(basename "$f")" "$legacy" "$C/readme/$(basename "$f" .cs).dll" "$S/UnityEngine.dll" "$I" "$C/player/Byoc.Runtime.dll" -- "$f"
    n=$((n + 1))
  done
  [ "$n" -gt 0 ] || fail "unity/README.md has no C# code block to compile"
}
standin "$WORK/standin2021" ""
compile_all "[2021.3]" "$WORK/standin2021" "$WORK/c" ""
standin "$WORK/standin2023" "UNITY_2023_1_OR_NEWER"
compile_all "[2023.1+]" "$WORK/standin2023" "$WORK/c2023" "UNITY_2022_2_OR_NEWER;UNITY_2023_1_OR_NEWER"

echo
echo "unity_check: the package's Unity-free logic (tests/unity/RuntimeLogicTests.cs) with mono"
L="$WORK/logic"; mkdir -p "$L" "$WORK/tmp_logic"
cp "$WORK/standin2021"/UnityEngine.dll "$WORK/standin2021"/UnityEditor.dll "$WORK/standin2021"/Unity.InputSystem.dll "$L/"
cp "$WORK/bin/Byoc.Interop.dll" "$WORK/c/editor/Byoc.Runtime.dll" "$WORK/c/editor/Byoc.Editor.dll" "$L/"
"${MCS[@]}" -warnaserror+ -target:exe -out:"$L/RuntimeLogicTests.exe" -r:"$L/UnityEngine.dll" -r:"$L/UnityEditor.dll" -r:"$L/Byoc.Interop.dll" -r:"$L/Byoc.Runtime.dll" -r:"$L/Byoc.Editor.dll" "$ROOT/tests/unity/RuntimeLogicTests.cs"
printf '<configuration>\n  <dllmap dll="byoc" target="%s" />\n</configuration>\n' "$WORK/lib/libbyoc.so" > "$L/Byoc.Interop.dll.config"
(cd "$L" && unset BYOC_ORT_LIB && LD_LIBRARY_PATH="$WORK/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
  mono --debug RuntimeLogicTests.exe --home "$HOME_DIR" --tmp "$WORK/tmp_logic" --adapter "$ADAPTER") || fail "runtime logic tests failed (above)"

# ---- (d) --------------------------------------------------------------------------------
step "(d) package metadata and static checks"
while IFS= read -r -d '' j; do
  python3 -c 'import json,sys; json.load(open(sys.argv[1]))' "$j" || fail "$j is not valid JSON"
done < <(find "$PKG" \( -name '*.json' -o -name '*.asmdef' \) -print0)
python3 - "$PKG/package.json" <<'PY' || fail "package.json is incomplete (above)"
import json, sys
p = json.load(open(sys.argv[1]))
for k in ("name", "version", "displayName", "unity", "dependencies", "samples"):
    assert k in p, "package.json lacks " + k
print("unity_check: package.json: %s %s, unity %s, %d sample(s)" % (p["name"], p["version"], p["unity"], len(p["samples"])))
PY
bash "$ROOT/tools/unity_meta.sh" --check "$PKG" || fail "missing or orphaned .meta files (above)"
python3 "$ROOT/tools/unity_static_check.py" "$PKG" --lib "$WORK/lib/libbyoc.so" || fail "the package fails the static checks (above)"
bash "$ROOT/tools/unity_static_check_test.sh" "$WORK/lib/libbyoc.so" || fail "a static check no longer catches the defect it exists for (above)"
command -v rustc >/dev/null 2>&1 || [ -x "$HOME/.cargo/bin/rustc" ] || fail "rustc not found"
RUSTC="$(command -v rustc || echo "$HOME/.cargo/bin/rustc")"
"$RUSTC" --edition 2021 --crate-type lib --emit metadata -o "$WORK/runtime_windows.rmeta" "$ROOT/crates/byoc-core/src/onnx/runtime_windows.rs" \
  || fail "crates/byoc-core/src/onnx/runtime_windows.rs (compiled into Windows builds only) does not type-check"
echo "unity_check: onnx/runtime_windows.rs type-checks (GetModuleHandleExW / GetModuleFileNameW; linked on Windows only)"

echo
echo "unity_check: OK"
