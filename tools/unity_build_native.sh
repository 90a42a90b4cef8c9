#!/usr/bin/env bash
# Builds libbyoc for one Unity platform and puts it, with ONNX Runtime where it can be fetched,
# in NATIVE_DIR/<platform>/ for tools/unity_package.sh. Run it on a machine that can build that
# platform (each needs its own Rust target, `rustup target add ...`, and toolchain):
#
#   tools/unity_build_native.sh PLATFORM NATIVE_DIR
#
#   linux-x86_64       Linux x86_64 host: cargo build --release --locked
#   windows-x86_64     Windows x64 host (MSVC): cargo build --release --locked -p byoc --target x86_64-pc-windows-msvc
#   macos-universal    macOS host: both apple-darwin targets, then lipo -create into one libbyoc.dylib
#   android-arm64-v8a  Android NDK + cargo-ndk: cargo ndk -t arm64-v8a build --release --locked -p byoc
#   ios                macOS + Xcode: cargo build --release --locked -p byoc --lib --target aarch64-apple-ios
#                      (libbyoc.a: the crate types include staticlib)
# ONNX Runtime: desktop platforms from the onnxruntime wheels on PyPI
# (tools/unity_fetch_onnxruntime.sh); Android from the onnxruntime-android AAR on Maven Central
# (jni/arm64-v8a/libonnxruntime.so: put it in NATIVE_DIR/android-arm64-v8a/ yourself); iOS from
# onnxruntime's xcframework (embedded in the Xcode project, not in the package).
#
# On this project's machines only linux-x86_64 can be built (no other Rust target can be
# installed); the other branches are written from the toolchains' documentation, untested here.
set -euo pipefail
fail() { echo "unity_build_native: FAILED: $*" >&2; exit 1; }
[ $# -eq 2 ] || { echo "usage: tools/unity_build_native.sh PLATFORM NATIVE_DIR" >&2; exit 2; }
PLATFORM="$1"; NATIVE="$2"
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
DST="$NATIVE/$PLATFORM"
mkdir -p "$DST"
cd "$ROOT"
put() { cp -L "$1" "$DST/$2.tmp" && mv -f "$DST/$2.tmp" "$DST/$2" && echo "unity_build_native: $DST/$2 <- $1"; }
case "$PLATFORM" in
  linux-x86_64)
    cargo build --release --locked
    put target/release/libbyoc.so libbyoc.so
    bash tools/unity_fetch_onnxruntime.sh linux-x86_64 "$NATIVE" ;;
  windows-x86_64)
    cargo build --release --locked -p byoc --target x86_64-pc-windows-msvc
    put target/x86_64-pc-windows-msvc/release/byoc.dll byoc.dll
    bash tools/unity_fetch_onnxruntime.sh windows-x86_64 "$NATIVE" ;;
  macos-universal)
    cargo build --release --locked -p byoc --target aarch64-apple-darwin
    cargo build --release --locked -p byoc --target x86_64-apple-darwin
    lipo -create -output "$DST/libbyoc.dylib" target/aarch64-apple-darwin/release/libbyoc.dylib target/x86_64-apple-darwin/release/libbyoc.dylib
    bash tools/unity_fetch_onnxruntime.sh macos-universal "$NATIVE" ;;
  android-arm64-v8a)
    command -v cargo-ndk >/dev/null || fail "cargo-ndk is not installed (cargo install cargo-ndk; set ANDROID_NDK_HOME)"
    cargo ndk -t arm64-v8a build --release --locked -p byoc
    put target/aarch64-linux-android/release/libbyoc.so libbyoc.so
    [ -f "$DST/libonnxruntime.so" ] || echo "unity_build_native: now put jni/arm64-v8a/libonnxruntime.so of the onnxruntime-android AAR (Maven Central, com.microsoft.onnxruntime:onnxruntime-android) in $DST/" ;;
  ios)
    cargo build --release --locked -p byoc --lib --target aarch64-apple-ios
    put target/aarch64-apple-ios/release/libbyoc.a libbyoc.a
    echo "unity_build_native: ONNX Runtime for iOS is not put in the package: add onnxruntime.xcframework (onnxruntime's iOS release) to the Xcode project as an embedded framework" ;;
  *) fail "unknown platform $PLATFORM (linux-x86_64, windows-x86_64, macos-universal, android-arm64-v8a, ios)" ;;
esac
