#!/bin/bash
# Mirror images of the training renders (the default) against `--no-mirror`, each pair in
# the same run:
# 1. seven ARKit faces at 2,000 renders each (`byoc faces`), adapters trained on their
#    character alone, scored on the 42 cells of other faces and on the captured take;
# 2. `make transfer`'s eight faces at 10,000 renders with the face library (datasets cached
#    in out/transfer; run `make transfer` first).
# README: "Mirror images". Its parts took 6.5 minutes per seven-face variant and 13-15 per
# library run on a quiet machine (datasets cached).
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
W=${W:-out/mirror_ab}

alone() { # OUT [flags]
  mkdir -p "$1"
  for a in $FACES; do
    $BIN train --dataset "$W/faces/${a}_arkit52" --out "$1/$a.byoc" --mediapipe-prior 0.5 ${2:-} > /dev/null
    for d in $FACES; do
      $BIN eval --adapter "$1/$a.byoc" --dataset "$W/faces/${d}_arkit52" --mediapipe-prior 0.5 --json 2>/dev/null | tail -1 > "$1/d_${a}_$d.json"
    done
    $BIN eval --adapter "$1/$a.byoc" --performance "$TAKE" --character "${GLB[$a]}" --mediapipe-prior 0.5 --json 2>/dev/null | tail -1 > "$1/p_$a.json"
  done
}
library() { # NAME [flags]
  $BIN transfer ${GLB[astronaut]} ${GLB[obama]} ${GLB[obama2]} ${GLB[biden]} ${GLB[group_man]} \
    ${GLB[group_woman_left]} ${GLB[group_woman_right]} $(ls ../shared/characters/vroid.glb 2>/dev/null) --n 10000 \
    --faces $BYOC_HOME/faces --performance "$TAKE" ${2:-} --json 2>/dev/null | tail -1 > $W/$1.json
}
[ -d $W/faces ] || $BIN faces --out $W/faces $(for f in $FACES; do echo -n "${GLB[$f]} "; done)
alone $W/alone_plain --no-mirror
alone $W/alone_mirror
library transfer_plain --no-mirror
library transfer_mirror

.cache/venv/bin/python tools/ab_summary.py "$W" alone_plain alone_mirror transfer_plain transfer_mirror
