#!/usr/bin/env bash
# Fetches ONNX Runtime for a desktop platform from the onnxruntime wheels on PyPI (they carry
# the plain C library beside the Python module) into NATIVE_DIR/<platform>/, where
# tools/unity_package.sh takes it from:
#
#   tools/unity_fetch_onnxruntime.sh PLATFORM NATIVE_DIR [VERSION]
#
# PLATFORM: linux-x86_64 | windows-x86_64 | macos-universal. VERSION: default the version the
# base model was provisioned with (BYOC_HOME/manifest.json "onnxruntime_library").
#   windows-x86_64   onnxruntime-V-cp311-cp311-win_amd64.whl: onnxruntime/capi/onnxruntime.dll
#                    (+ onnxruntime_providers_shared.dll)
#   macos-universal  onnxruntime-V-cp311-cp311-macosx_*_arm64.whl: capi/libonnxruntime.V.dylib,
#                    as libonnxruntime.dylib. 1.32.0 has arm64 wheels only: Intel Macs need
#                    ONNX Runtime from elsewhere (GitHub release onnxruntime-osx-x86_64), lipo'd in.
#   linux-x86_64     the manylinux x86_64 wheel: capi/libonnxruntime.so.V (what make models does)
# Android (the onnxruntime-android AAR on Maven Central, jni/arm64-v8a/libonnxruntime.so) and
# iOS (onnxruntime-c / onnxruntime.xcframework) are not on PyPI: see unity/Plugins/README.md.
set -euo pipefail
fail() { echo "unity_fetch_onnxruntime: FAILED: $*" >&2; exit 1; }
[ $# -ge 2 ] && [ $# -le 3 ] || { echo "usage: tools/unity_fetch_onnxruntime.sh PLATFORM NATIVE_DIR [VERSION]" >&2; exit 2; }
PLATFORM="$1"; NATIVE="$2"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
HOME_DIR="${BYOC_HOME:-$ROOT/.cache/byoc}"
VERSION="${3:-}"
if [ -z "$VERSION" ]; then
  VERSION="$(python3 -c 'import json,sys,re; m=re.search(r"(\d+\.\d+\.\d+)", json.load(open(sys.argv[1])).get("onnxruntime_library","")); print(m.group(1) if m else "")' "$HOME_DIR/manifest.json" 2>/dev/null || true)"
fi
[ -n "$VERSION" ] || fail "no VERSION given and none in $HOME_DIR/manifest.json"
PIP="$ROOT/.cache/venv/bin/pip"; [ -x "$PIP" ] || PIP="python3 -m pip"
case "$PLATFORM" in
  windows-x86_64)  PLATS=(--platform win_amd64) ;;
  macos-universal) PLATS=(--platform macosx_14_0_universal2 --platform macosx_14_0_arm64 --platform macosx_13_0_universal2 --platform macosx_13_0_arm64) ;;
  linux-x86_64)    PLATS=(--platform manylinux_2_28_x86_64 --platform manylinux_2_27_x86_64 --platform manylinux_2_17_x86_64) ;;
  *) fail "$PLATFORM: no PyPI wheel carries ONNX Runtime for it (see unity/Plugins/README.md)" ;;
esac
TMP="$(mktemp -d "${TMPDIR:-/tmp}/byoc_ort.XXXXXX")"
trap 'rm -rf "$TMP"' EXIT
echo "unity_fetch_onnxruntime: onnxruntime==$VERSION for $PLATFORM from PyPI"
$PIP download --quiet --no-deps --only-binary=:all: "${PLATS[@]}" --python-version 311 "onnxruntime==$VERSION" -d "$TMP" \
  || fail "pip could not download onnxruntime==$VERSION for $PLATFORM"
WHL="$(ls "$TMP"/*.whl | head -1)"
DST="$NATIVE/$PLATFORM"
mkdir -p "$DST"
python3 - "$WHL" "$DST" "$PLATFORM" <<'PY'
import re, sys, zipfile, os
whl, dst, plat = sys.argv[1:]
z = zipfile.ZipFile(whl)
want = {
    "windows-x86_64": [(r"onnxruntime/capi/onnxruntime\.dll$", "onnxruntime.dll"),
                       (r"onnxruntime/capi/onnxruntime_providers_shared\.dll$", "onnxruntime_providers_shared.dll")],
    "macos-universal": [(r"onnxruntime/capi/libonnxruntime\.[\d.]+\.dylib$", "libonnxruntime.dylib")],
    "linux-x86_64": [(r"onnxruntime/capi/libonnxruntime\.so\.[\d.]+$", "libonnxruntime.so")],
}[plat]
for pattern, name in want:
    m = [n for n in z.namelist() if re.search(pattern, n)]
    if not m:
        sys.exit("unity_fetch_onnxruntime: FAILED: %s has no %s" % (os.path.basename(whl), pattern))
    tmp = os.path.join(dst, name + ".tmp")
    with z.open(m[0]) as src, open(tmp, "wb") as out:
        out.write(src.read())
    os.replace(tmp, os.path.join(dst, name))
    print("unity_fetch_onnxruntime: %s/%s from %s" % (dst, name, os.path.basename(whl)))
PY
