#!/bin/bash
# A host's dataset with and without its mesh (`byoc_dataset_set_mesh`): the VRoid's 42
# expression shapes (Fcl_*, as tools/retarget_ab.sh picks them) trained through the C ABI the
# way the Unity wizard trains them (tools/host_mesh_ab.rs), with the face library read by
# the renders, then by the mesh's motions, on the same 10,000 renders; each scored like
# tools/retarget_ab.sh's rows: on its own test renders, on three faces the library does not
# hold (their labels read under the character's blendshapes by its glTF's motions, and the
# face-motion error), and on the captured take on its own head. README: "Characters of
# other names". Needs ../shared/characters/vroid.glb and tools/retarget_ab.sh's test faces
# and VRoid dataset (out/retarget_ab: run that script first).
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
R=${R:-out/retarget_ab}
W=${W:-out/host_mesh_ab}
N=${N:-10000}
VROID=../shared/characters/vroid.glb
[ -f "$VROID" ] || { echo "host_mesh_ab: $VROID is missing (../shared/characters)" >&2; exit 1; }
for d in test_obama test_obama2 test_biden own_vroid_fcl; do
  [ -f "$R/$d/manifest.json" ] || { echo "host_mesh_ab: $R/$d is missing: run tools/retarget_ab.sh first" >&2; exit 1; }
done
names=$($BIN character info "$VROID" | awk 'NR > 1 {print $2}' | grep '^Fcl_' | grep -v 'Fcl_HA_\|Neutral' | .cache/venv/bin/python -c 'import json, sys; print(json.dumps(sys.stdin.read().split()))')
if [ ! -f "$W/mesh.byoc" ]; then
  cargo run --release --locked -q --example host_mesh_ab -- "$VROID" "$names" "$N" "$W"
fi
for v in renders mesh; do
  own=$($BIN eval --adapter "$W/$v.byoc" --dataset "$W/own")
  echo "library read by the $v: own renders $(echo "$own" | grep 'test MAE' | sed 's/.*= //; s/ of predicting.*//'), mean r $(echo "$own" | grep 'Pearson r' | awk '{print $4}' | tr -d ,)"
  for f in obama obama2 biden; do
    out=$($BIN eval --adapter "$W/$v.byoc" --dataset "$R/test_$f" --character-dataset "$R/own_vroid_fcl")
    echo "  on $f: labels $(echo "$out" | grep 'test MAE' | sed 's/.*= //; s/ of predicting.*//') of predicting 0, mean r $(echo "$out" | grep 'Pearson r' | awk '{print $4}' | tr -d ,); face motion $(echo "$out" | grep 'face motion' | sed -E 's/.*from the face.s = ([0-9.]+) of staying.*/\1/') of staying at rest"
  done
  $BIN eval --adapter "$W/$v.byoc" --performance "$TAKE" --character-dataset "$R/own_vroid_fcl" 2>/dev/null | grep -E 'found [0-9]' | sed 's/^ */  the take: /'
done
