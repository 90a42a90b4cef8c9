#!/bin/bash
# Characters whose blendshapes carry no ARKit names, trained with the face library read
# under their blendshapes by what each does to the face (`byoc adapt`, the default), the
# same with `--prior-by-motion` (the MediaPipe prior, at its default 0.5, reaching those
# blendshapes the same way), and trained alone on the same renders (`byoc train` on the
# dataset `adapt` made; no prior reaches a blendshape of other names), each scored
# on three faces the library does not hold (obama, obama2, biden: 2,000 renders each) with
# `byoc eval --character-dataset`: their labels read the same way, and the face-motion error;
# and on the captured take played on its own head, beside FaceLandmarker.
# The characters: the sample astronaut_vroid113 and, when ../shared has it, the VRoid's own
# 42 expression shapes (Fcl_*, its ARKit set left out). README: "Characters of other names".
# Needs the face library with motions (`make demo`, or `byoc faces` after an older build).
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
W=${W:-out/retarget_ab}
# which trainings to compare (VARIANTS="alone lib" for the two that share one dataset)
VARIANTS=${VARIANTS:-alone lib terms rend}
# the sampler `byoc adapt` draws the character's own renders with (SAMPLER=expressions-by-motion
# for the expressions read through the mesh; README, "Characters of other names")
SAMPLER=${SAMPLER:-default}
mkdir -p "$W"
TEST="obama obama2 biden"
for f in $TEST; do
  [ -f "$W/test_$f/manifest.json" ] || $BIN dataset --character "${GLB[$f]}" --n 2000 --seed 7 --out "$W/test_$f" > "$W/test_$f.log"
done
run() {
  local c=$1; shift
  [ -f "$W/$c.lib.byoc" ] || $BIN adapt --sampler "$SAMPLER" --character "$@" --out "$W/$c.lib.byoc" --dataset-out "$W/own_$c" > "$W/$c.lib.log" 2>&1
  [[ " $VARIANTS " != *" terms "* || -f "$W/$c.terms.byoc" ]] || $BIN adapt --sampler "$SAMPLER" --character "$@" --prior-by-motion --out "$W/$c.terms.byoc" > "$W/$c.terms.log" 2>&1
  [[ " $VARIANTS " != *" rend "* || -f "$W/$c.rend.byoc" ]] || $BIN adapt --sampler "$SAMPLER" --character "$@" --retarget-by renders --out "$W/$c.rend.byoc" > "$W/$c.rend.log" 2>&1
  [[ " $VARIANTS " != *" alone "* || -f "$W/$c.alone.byoc" ]] || $BIN train --dataset "$W/own_$c" --out "$W/$c.alone.byoc" > "$W/$c.alone.log"
  for v in $VARIANTS; do
    own=$($BIN eval --adapter "$W/$c.$v.byoc" --dataset "$W/own_$c")
    case $v in alone) what=alone;; lib) what='with the library';; terms) what='with the library and the prior by motion (0.5)';; rend) what='with the library read by the renders, as a host dataset is';; esac
    echo "$c, trained $what: own renders $(echo "$own" | grep 'test MAE' | sed 's/.*= //; s/ of predicting.*//'), mean r $(echo "$own" | grep 'Pearson r' | awk '{print $4}' | tr -d ,)"
    for f in $TEST; do
      out=$($BIN eval --adapter "$W/$c.$v.byoc" --dataset "$W/test_$f" --character-dataset "$W/own_$c")
      echo "  on $f: labels $(echo "$out" | grep 'test MAE' | sed 's/.*= //; s/ of predicting.*//') of predicting 0, mean r $(echo "$out" | grep 'Pearson r' | awk '{print $4}' | tr -d ,); face motion $(echo "$out" | grep 'face motion' | sed -E 's/.*from the face.s = ([0-9.]+) of staying.*/\1/') of staying at rest (retargeted labels $(echo "$out" | grep 'face motion' | sed 's/.* = //'))"
    done
    # the captured take on its own head (a face no adapter saw), beside FaceLandmarker's
    # scores reaching the character's blendshapes through the library's faces
    $BIN eval --adapter "$W/$c.$v.byoc" --performance "$TAKE" --character-dataset "$W/own_$c" 2>/dev/null | grep -E 'found [0-9]' | sed 's/^ */  the take: /'
  done
}
run vroid113 "${CH}/astronaut_vroid113.glb"
if [ -f ../shared/characters/vroid.glb ]; then
  names=$($BIN character info ../shared/characters/vroid.glb | awk 'NR > 1 {print $2}' | grep '^Fcl_' | grep -v 'Fcl_HA_\|Neutral' | .cache/venv/bin/python -c 'import json, sys; print(json.dumps(sys.stdin.read().split()))')
  run vroid_fcl ../shared/characters/vroid.glb --topology "$names"
fi
# The map itself, checked where the names say what it should give: each test face read
# under an ARKit face of the library and under the VRoid's own ARKit set as if their names
# were unknown, scored against the names both have (`byoc retarget` prints it), by the
# meshes and by the renders.
if [ -f ../shared/characters/vroid.glb ]; then
  arkit=$($BIN character info ../shared/characters/vroid.glb | awk 'NR > 1 {print $2}' | grep -v '^Fcl_\|^viseme\|Neutral' | .cache/venv/bin/python -c 'import json, sys; print(json.dumps(sys.stdin.read().split()))')
  [ -f "$W/vroid_arkit/manifest.json" ] || $BIN dataset --character ../shared/characters/vroid.glb --topology "$arkit" --n 2000 --out "$W/vroid_arkit" > "$W/vroid_arkit.log"
fi
for by in mesh renders; do
  for to in "$BYOC_HOME/faces/astronaut_arkit52" "$W/vroid_arkit"; do
    [ -f "$to/manifest.json" ] || continue
    for f in $TEST; do
      echo "by the $by, $f read under $(basename "$to"): $($BIN retarget --by $by --dataset "$W/test_$f" --to "$to" --out "$W/map_check" | grep 'names both have' | sed 's/.*have: //')"
    done
  done
done
