#!/bin/bash
# Training through the MediaPipe prior (`--prior-in-loss`: the loss taken on (1 - w) *
# network + w * MediaPipe's score) against the same run's baseline (the score mixed in only
# when predicting).
# 1. Seven ARKit faces at 2,000 renders each (`byoc faces`), adapters trained on their
#    character alone, scored on the 42 cells of other faces and on the captured take.
# 2. `make transfer`'s eight faces at 10,000 renders with the face library (datasets cached
#    in out/transfer; run `make transfer` first), baseline and training through the prior.
# README: "Training through the prior". Its parts took 5 minutes per seven-face variant and
# 15-17 per library run on a quiet machine (datasets cached): about 70 minutes in all.
# Measured before training used mirror images and stopped drawing unused jitter gains, so a
# run today gives figures a little different (add --no-mirror to come closer).
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
W=${W:-out/prior_loss_ab}

# score OUT PRIOR [--prior-in-loss]
score() {
  mkdir -p "$1"
  for a in $FACES; do
    $BIN train --dataset "$W/faces/${a}_arkit52" --out "$1/$a.byoc" --mediapipe-prior "$2" ${3:-} > /dev/null
    for d in $FACES; do
      $BIN eval --adapter "$1/$a.byoc" --dataset "$W/faces/${d}_arkit52" --mediapipe-prior "$2" --json 2>/dev/null | tail -1 > "$1/d_${a}_$d.json"
    done
    $BIN eval --adapter "$1/$a.byoc" --performance "$TAKE" --character "${GLB[$a]}" --mediapipe-prior "$2" --json 2>/dev/null | tail -1 > "$1/p_$a.json"
  done
}
[ -d $W/faces ] || $BIN faces --out $W/faces $(for f in $FACES; do echo -n "${GLB[$f]} "; done)
score $W/base0.5 0.5
score $W/through0.5 0.5 --prior-in-loss
score $W/through0.75 0.75 --prior-in-loss

library() { # NAME PRIOR [--prior-in-loss]
  $BIN transfer ${GLB[astronaut]} ${GLB[obama]} ${GLB[obama2]} ${GLB[biden]} ${GLB[group_man]} \
    ${GLB[group_woman_left]} ${GLB[group_woman_right]} $(ls ../shared/characters/vroid.glb 2>/dev/null) --n 10000 \
    --faces $BYOC_HOME/faces --mediapipe-prior $2 ${3:-} --performance "$TAKE" --json 2>/dev/null | tail -1 > $W/$1.json
}
library transfer_base0.5 0.5
library transfer_through0.5 0.5 --prior-in-loss
library transfer_through0.75 0.75 --prior-in-loss

.cache/venv/bin/python tools/ab_summary.py "$W" base0.5 through0.5 through0.75 transfer_base0.5 transfer_through0.5 transfer_through0.75
