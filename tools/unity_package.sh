#!/usr/bin/env bash
# Assembles the distributable Unity package from native libraries built on each platform:
#
#   tools/unity_package.sh [--linux-lib LIB] OUT_DIR NATIVE_DIR BYOC_HOME [ADAPTER]
#
# NATIVE_DIR holds one folder per platform, filled on (or copied from) the machine that builds
# it (unity/Plugins/README.md: tools/unity_build_native.sh PLATFORM NATIVE_DIR there):
#   linux-x86_64/       libbyoc.so, libonnxruntime.so
#   windows-x86_64/     byoc.dll, onnxruntime.dll (+ onnxruntime_providers_shared.dll)
#   macos-universal/    libbyoc.dylib, libonnxruntime.dylib
#   android-arm64-v8a/  libbyoc.so, libonnxruntime.so
#   ios/                libbyoc.a
# --linux-lib LIB first stages this machine's build there: LIB and BYOC_HOME/lib/libonnxruntime.so.
#
#   OUT_DIR/com.byoc.facial-animation/            the package folder (unity/ plus):
#     Plugins/<platform folder>/...                 every complete platform, each file with a
#                                                   PluginImporter .meta for its platform only
#     Plugins/platforms.json                        {"included": [...], "missing": {platform: why}}
#     Models~/models/*.onnx, face_indices.json, manifest.json     the base model
#     Models~/faces/<face>/                         the face library (FACES_DIR, default
#                                                   BYOC_HOME/faces, when there is one)
#     Samples~/FaceDemo/Characters/                 the sample character and its adapter (ADAPTER,
#                                                   default .cache/adapters/astronaut_arkit52.byoc)
#   OUT_DIR/com.byoc.facial-animation-VERSION.tgz  the same as a tarball (package/ prefix, as
#       npm packs it): Package Manager > + > Add package from tarball.
#
# A platform with none of its files is reported as missing (with how to build it) and left out;
# one with only some of them is left out too, naming what is missing: never shipped half-built.
# REQUIRE_PLATFORMS=p1,p2 (or "all") makes a missing platform an error. The assembled folder
# must pass tools/unity_static_check.py (samples, asmdefs, modules, .meta plugin settings).
set -euo pipefail

fail() { echo "unity_package: FAILED: $*" >&2; exit 1; }
ROOT="$(cd "$(dirname "$0")/.." && pwd)"

LINUX_LIB=""
if [ "${1:-}" = "--linux-lib" ]; then LINUX_LIB="$2"; shift 2; fi
[ $# -ge 3 ] && [ $# -le 4 ] || { echo "usage: tools/unity_package.sh [--linux-lib LIB] OUT_DIR NATIVE_DIR BYOC_HOME [ADAPTER]" >&2; exit 2; }
OUT="$1"; NATIVE="$2"; HOME_DIR="$3"
ADAPTER="${4:-$ROOT/.cache/adapters/astronaut_arkit52.byoc}"
PKG_SRC="$ROOT/unity"
PLATFORMS=(linux-x86_64 windows-x86_64 macos-universal android-arm64-v8a ios)

# platform -> Plugins/ folder, the files it needs, the format check, how to build it
folder_of() {
  case "$1" in
    linux-x86_64) echo "Plugins/Linux/x86_64" ;; windows-x86_64) echo "Plugins/Windows/x86_64" ;;
    macos-universal) echo "Plugins/macOS" ;; android-arm64-v8a) echo "Plugins/Android/arm64-v8a" ;; ios) echo "Plugins/iOS" ;;
  esac
}
files_of() {
  case "$1" in
    linux-x86_64|android-arm64-v8a) echo "libbyoc.so libonnxruntime.so" ;; windows-x86_64) echo "byoc.dll onnxruntime.dll" ;;
    macos-universal) echo "libbyoc.dylib libonnxruntime.dylib" ;; ios) echo "libbyoc.a" ;;
  esac
}
extras_of() { case "$1" in windows-x86_64) echo "onnxruntime_providers_shared.dll" ;; esac; }
how_of() {
  case "$1" in
    linux-x86_64) echo "on Linux x86_64: make build models, then tools/unity_package.sh --linux-lib target/release/libbyoc.so ... (make unity-package does it)" ;;
    windows-x86_64) echo "on Windows x64: tools/unity_build_native.sh windows-x86_64 NATIVE_DIR (cargo build --release --target x86_64-pc-windows-msvc; ONNX Runtime from the PyPI win_amd64 wheel: tools/unity_fetch_onnxruntime.sh windows-x86_64 NATIVE_DIR works anywhere)" ;;
    macos-universal) echo "on macOS: tools/unity_build_native.sh macos-universal NATIVE_DIR (cargo build for aarch64- and x86_64-apple-darwin, lipo; ONNX Runtime from the PyPI macosx arm64 wheel)" ;;
    android-arm64-v8a) echo "with the Android NDK: tools/unity_build_native.sh android-arm64-v8a NATIVE_DIR (cargo ndk -t arm64-v8a; ONNX Runtime: jni/arm64-v8a/libonnxruntime.so of the onnxruntime-android AAR on Maven Central)" ;;
    ios) echo "on macOS with Xcode: tools/unity_build_native.sh ios NATIVE_DIR (cargo build --release --target aarch64-apple-ios gives libbyoc.a; ONNX Runtime: onnxruntime.xcframework, embedded in the Xcode project)" ;;
  esac
}
format_ok() { # FILE PLATFORM
  local magic; magic="$(head -c 20 "$1" | od -An -tx1 | tr -d ' \n')"
  case "$2" in
    linux-x86_64) [ "${magic:0:8}" = 7f454c46 ] && [ "${magic:36:4}" = 3e00 ] ;;
    android-arm64-v8a) [ "${magic:0:8}" = 7f454c46 ] && [ "${magic:36:4}" = b700 ] ;;
    windows-x86_64) [ "${magic:0:4}" = 4d5a ] ;;
    macos-universal) case "${magic:0:8}" in cafebabe|cffaedfe) true ;; *) false ;; esac ;;
    ios) [ "${magic:0:16}" = 213c617263683e0a ] ;;
  esac
}

[ -f "$PKG_SRC/package.json" ] || fail "$PKG_SRC/package.json not found"
[ -d "$HOME_DIR/models" ] || fail "BYOC_HOME $HOME_DIR has no models/ folder (run make models)"
[ -f "$HOME_DIR/manifest.json" ] || fail "BYOC_HOME $HOME_DIR has no manifest.json (run make models)"
[ -f "$HOME_DIR/face_indices.json" ] || fail "BYOC_HOME $HOME_DIR has no face_indices.json (run make models)"
ls "$HOME_DIR"/models/*.onnx >/dev/null 2>&1 || fail "BYOC_HOME $HOME_DIR/models has no .onnx models (run make models)"
bash "$ROOT/tools/unity_meta.sh" --check "$PKG_SRC" >/dev/null || fail "unity/ has missing or orphaned .meta files: run tools/unity_meta.sh"

mkdir -p "$NATIVE"
if [ -n "$LINUX_LIB" ]; then
  [ -f "$LINUX_LIB" ] || fail "--linux-lib $LINUX_LIB: no such file (build it: cargo build --release)"
  ORT=""
  for c in "$HOME_DIR/lib/libonnxruntime.so" "$HOME_DIR"/lib/libonnxruntime.so.*; do
    [ -f "$c" ] && { ORT="$c"; break; }
  done
  [ -n "$ORT" ] || fail "no ONNX Runtime in $HOME_DIR/lib (libonnxruntime.so*; run make models)"
  mkdir -p "$NATIVE/linux-x86_64"
  cp -L "$LINUX_LIB" "$NATIVE/linux-x86_64/libbyoc.so.tmp" && mv -f "$NATIVE/linux-x86_64/libbyoc.so.tmp" "$NATIVE/linux-x86_64/libbyoc.so"
  cp -L "$ORT" "$NATIVE/linux-x86_64/libonnxruntime.so.tmp" && mv -f "$NATIVE/linux-x86_64/libonnxruntime.so.tmp" "$NATIVE/linux-x86_64/libonnxruntime.so"
fi

NAME="$(sed -n 's/^ *"name": *"\([^"]*\)".*/\1/p' "$PKG_SRC/package.json" | head -1)"
VERSION="$(sed -n 's/^ *"version": *"\([^"]*\)".*/\1/p' "$PKG_SRC/package.json" | head -1)"
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"
DST="$OUT/$NAME"
echo "unity_package: assembling $NAME $VERSION in $DST from $NATIVE"
rm -rf "$DST"
mkdir -p "$DST"
# the package sources (the sample included), without hidden files (.gitkeep)
(cd "$PKG_SRC" && find . -mindepth 1 -name '.*' -prune -o -type f -print0 | xargs -0 -I{} cp --parents {} "$DST/")

guid_of() { printf '%s/%s' "$NAME" "$1" | md5sum | cut -c1-32; }
folder_meta() { # REL (written once)
  [ -f "$DST/$1.meta" ] && return
  printf 'fileFormatVersion: 2\nguid: %s\nfolderAsset: yes\nDefaultImporter:\n  externalObjects: {}\n  userData: \n  assetBundleName: \n  assetBundleVariant: \n' "$(guid_of "$1")" > "$DST/$1.meta"
}

# ---- native libraries, per platform --------------------------------------------------------
included=(); declare -A missing=()
for p in "${PLATFORMS[@]}"; do
  src="$NATIVE/$p"; have=(); lack=()
  for f in $(files_of "$p"); do if [ -f "$src/$f" ]; then have+=("$f"); else lack+=("$f"); fi; done
  if [ ${#have[@]} -eq 0 ]; then
    missing[$p]="not built: $(how_of "$p")"
    continue
  fi
  if [ ${#lack[@]} -gt 0 ]; then
    missing[$p]="incomplete, left out: $src has ${have[*]} but not ${lack[*]}; $(how_of "$p")"
    continue
  fi
  bad=""
  for f in $(files_of "$p") $(extras_of "$p"); do
    [ -f "$src/$f" ] || continue
    format_ok "$src/$f" "$p" || bad="$bad $f"
  done
  [ -z "$bad" ] || fail "$p:$bad in $src are not $p libraries (wrong build target?)"
  if [ "$p" = macos-universal ]; then
    for f in $(files_of "$p"); do
      [ "$(head -c 4 "$src/$f" | od -An -tx1 | tr -d ' \n')" = cafebabe ] \
        || echo "unity_package: warning: macos-universal/$f is a single-architecture Mach-O, not universal: Macs of the other architecture cannot load it"
    done
  fi
  if [ "$p" = linux-x86_64 ] && nm -D --defined-only "$src/libbyoc.so" | grep -qw byoc_debug_panic; then
    fail "$src/libbyoc.so exports byoc_debug_panic: the test-exports build (crates/byoc-test-exports); package the plain cargo build --release"
  fi
  dir="$(folder_of "$p")"
  mkdir -p "$DST/$dir"
  # folder metas for every level under Plugins/
  d="$dir"; while [ "$d" != "Plugins" ] && [ "$d" != "." ]; do folder_meta "$d"; d="$(dirname "$d")"; done
  for f in $(files_of "$p") $(extras_of "$p"); do
    [ -f "$src/$f" ] || continue
    cp -L "$src/$f" "$DST/$dir/$f"
    bash "$ROOT/tools/unity_plugin_meta.sh" "$p" "$DST/$dir/$f" "$NAME/$dir/$f"
  done
  included+=("$p")
  echo "unity_package: $p -> $dir: $(cd "$DST/$dir" && ls | grep -v '\.meta$' | tr '\n' ' ')"
done
MISSING_TSV="$(mktemp "${TMPDIR:-/tmp}/byoc_missing.XXXXXX")"
for p in "${!missing[@]}"; do printf '%s\t%s\n' "$p" "${missing[$p]}" >> "$MISSING_TSV"; done
mkdir -p "$DST/Plugins"
python3 - "$DST/Plugins/platforms.json" "$MISSING_TSV" "${included[@]}" <<'PY'
import json, sys
out, tsv, included = sys.argv[1], sys.argv[2], sys.argv[3:]
missing = dict(l.rstrip("\n").split("\t", 1) for l in open(tsv) if l.strip())
with open(out + ".tmp", "w") as f:
    json.dump({"included": included, "missing": {p: missing[p] for p in sorted(missing)}}, f, indent=2)
    f.write("\n")
import os; os.replace(out + ".tmp", out)
PY
rm -f "$MISSING_TSV"
bash "$ROOT/tools/unity_meta.sh" "$DST" >/dev/null # platforms.json.meta
for p in "${PLATFORMS[@]}"; do
  if [ -n "${missing[$p]:-}" ]; then echo "unity_package: MISSING $p: ${missing[$p]}"; fi
done
if [ ${#included[@]} -eq 0 ]; then fail "no platform's libraries in $NATIVE: the package would load on none"; fi
if [ -n "${REQUIRE_PLATFORMS:-}" ]; then
  req="$REQUIRE_PLATFORMS"; [ "$req" = all ] && req="$(IFS=,; echo "${PLATFORMS[*]}")"
  for p in ${req//,/ }; do [ -z "${missing[$p]:-}" ] || fail "REQUIRE_PLATFORMS: $p is missing: ${missing[$p]}"; done
fi

# ---- the base model (a ~ folder: Unity does not import it; the Editor reads it in place) -----
mkdir -p "$DST/Models~/models"
cp "$HOME_DIR"/models/*.onnx "$DST/Models~/models/"
cp "$HOME_DIR/face_indices.json" "$HOME_DIR/manifest.json" "$DST/Models~/"
echo "unity_package: Models~/: $(cd "$DST/Models~" && find . -type f | sed 's|^\./||' | sort | tr '\n' ' ')"
# the face library the training wizard adds (FACES_DIR, default BYOC_HOME/faces: `byoc faces`):
# editor only, like the rest of Models~ (builds copy the base model's files alone)
FACES_DIR="${FACES_DIR:-$HOME_DIR/faces}"
faces=0
for e in "$FACES_DIR"/*/; do
  [ -f "$e/manifest.json" ] || continue
  mkdir -p "$DST/Models~/faces"; cp -R "${e%/}" "$DST/Models~/faces/"; faces=$((faces + 1))
done
if [ "$faces" -gt 0 ]; then echo "unity_package: Models~/faces/: $faces faces ($(du -sh "$DST/Models~/faces" | cut -f1)): $(ls "$DST/Models~/faces" | tr '\n' ' ')"
else echo "unity_package: warning: no face library in $FACES_DIR (make library, byoc faces): the wizard will train each character on its own renders alone"; fi

# ---- the sample's character and adapter -----------------------------------------------------
SAMPLE="$DST/Samples~/FaceDemo"
[ -d "$SAMPLE" ] || fail "the package has no Samples~/FaceDemo (unity/Samples~/FaceDemo)"
mkdir -p "$SAMPLE/Characters"
CHAR="$ROOT/Samples~/Characters/astronaut_arkit52.glb"
if [ -f "$CHAR" ]; then cp "$CHAR" "$SAMPLE/Characters/"; else echo "unity_package: warning: $CHAR not found, the sample has no character"; fi
if [ -f "$ADAPTER" ]; then cp "$ADAPTER" "$SAMPLE/Characters/astronaut_arkit52.byoc"
else echo "unity_package: warning: adapter $ADAPTER not found, the sample has no adapter (train one: make demo)"; fi
echo "unity_package: Samples~/FaceDemo/: $(cd "$SAMPLE" && find . -type f | sed 's|^\./||' | sort | tr '\n' ' ')"

# ---- checks of what was assembled ----------------------------------------------------------
bash "$ROOT/tools/unity_meta.sh" --check "$DST" || fail "the assembled package has missing or orphaned .meta files"
LIBARG=()
[ -f "$DST/Plugins/Linux/x86_64/libbyoc.so" ] && LIBARG=(--lib "$DST/Plugins/Linux/x86_64/libbyoc.so")
python3 "$ROOT/tools/unity_static_check.py" "$DST" "${LIBARG[@]}" --require-platforms "$(IFS=,; echo "${included[*]}")" \
  || fail "the assembled package does not pass the static checks (above)"

TGZ="$OUT/$NAME-$VERSION.tgz"
STAGE="$(mktemp -d "${TMPDIR:-/tmp}/byoc_unity_package.XXXXXX")"
trap 'rm -rf "$STAGE"' EXIT
cp -R "$DST" "$STAGE/package"
tar czf "$TGZ.tmp" -C "$STAGE" package && mv -f "$TGZ.tmp" "$TGZ"
echo "unity_package: $TGZ ($(du -h "$TGZ" | cut -f1)); platforms: ${included[*]}"
echo "unity_package: install: Package Manager > + > Add package from tarball... > $(basename "$TGZ")"
echo "unity_package:      or: Add package from disk... > $DST/package.json"
