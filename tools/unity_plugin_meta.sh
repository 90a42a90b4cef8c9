#!/usr/bin/env bash
# Writes the Unity .meta (PluginImporter) of a native library for one platform:
#
#   tools/unity_plugin_meta.sh PLATFORM FILE GUID_SEED
#
# PLATFORM: linux-x86_64 | windows-x86_64 | macos-universal | android-arm64-v8a | ios
# FILE: the library (FILE.meta is written next to it); GUID_SEED: a string the GUID is
# derived from (md5), e.g. "<package>/<path in the package>", so rebuilds give the same GUID.
#
# Each library is enabled for its own platform only: the Editor of that OS and CPU (desktop
# platforms) and its player target; every other target is excluded, so same-named files of
# two platforms (libbyoc.so for Linux and Android) never clash. tools/unity_static_check.py
# checks these settings.
set -euo pipefail
[ $# -eq 3 ] || { echo "usage: tools/unity_plugin_meta.sh PLATFORM FILE GUID_SEED" >&2; exit 2; }
PLATFORM="$1"; FILE="$2"; SEED="$3"
GUID="$(printf '%s' "$SEED" | md5sum | cut -c1-32)"

# per platform: editor OS/CPU (empty: not for the Editor), the enabled player target and its CPU
case "$PLATFORM" in
  linux-x86_64)      EDITOR_OS=Linux;   EDITOR_CPU=x86_64; TARGET="Standalone: Linux64";      CPU=x86_64 ;;
  windows-x86_64)    EDITOR_OS=Windows; EDITOR_CPU=x86_64; TARGET="Standalone: Win64";        CPU=x86_64 ;;
  macos-universal)   EDITOR_OS=OSX;     EDITOR_CPU=AnyCPU; TARGET="Standalone: OSXUniversal"; CPU=AnyCPU ;;
  android-arm64-v8a) EDITOR_OS="";      EDITOR_CPU="";     TARGET="Android: Android";         CPU=ARM64 ;;
  ios)               EDITOR_OS="";      EDITOR_CPU="";     TARGET="iPhone: iOS";              CPU=AnyCPU ;;
  *) echo "unity_plugin_meta: unknown platform $PLATFORM" >&2; exit 2 ;;
esac
excl() { [ "$1" = "$TARGET" ] && echo 0 || echo 1; }

{
  cat <<EOF2
fileFormatVersion: 2
guid: $GUID
PluginImporter:
  externalObjects: {}
  serializedVersion: 2
  iconMap: {}
  executionOrder: {}
  defineConstraints: []
  isPreloaded: 0
  isOverridable: 0
  isExplicitlyReferenced: 0
  validateReferences: 1
  platformData:
  - first:
      : Any
    second:
      enabled: 0
      settings:
        Exclude Android: $(excl "Android: Android")
        Exclude Editor: $([ -n "$EDITOR_OS" ] && echo 0 || echo 1)
        Exclude Linux64: $(excl "Standalone: Linux64")
        Exclude OSXUniversal: $(excl "Standalone: OSXUniversal")
        Exclude Win: 1
        Exclude Win64: $(excl "Standalone: Win64")
        Exclude iOS: $(excl "iPhone: iOS")
  - first:
      Any: 
    second:
      enabled: 0
      settings: {}
EOF2
  if [ -n "$EDITOR_OS" ]; then
    cat <<EOF2
  - first:
      Editor: Editor
    second:
      enabled: 1
      settings:
        CPU: $EDITOR_CPU
        DefaultValueInitialized: true
        OS: $EDITOR_OS
EOF2
  else
    cat <<EOF2
  - first:
      Editor: Editor
    second:
      enabled: 0
      settings:
        CPU: AnyCPU
        DefaultValueInitialized: true
        OS: AnyOS
EOF2
  fi
  for t in "Android: Android" "Standalone: Linux64" "Standalone: OSXUniversal" "Standalone: Win" "Standalone: Win64" "iPhone: iOS"; do
    if [ "$t" = "$TARGET" ]; then en=1; c="$CPU"; else en=0; c=None; fi
    [ "$t" = "iPhone: iOS" ] && [ "$en" = 0 ] && c=AnyCPU
    printf '  - first:\n      %s\n    second:\n      enabled: %s\n      settings:\n        CPU: %s\n' "$t" "$en" "$c"
    if [ "$t" = "iPhone: iOS" ]; then
      printf '        AddToEmbeddedBinaries: false\n        CompileFlags: \n        FrameworkDependencies: \n'
    fi
  done
  cat <<EOF2
  userData: 
  assetBundleName: 
  assetBundleVariant: 
EOF2
} > "$FILE.meta.tmp"
mv "$FILE.meta.tmp" "$FILE.meta"
