#!/bin/bash
# The camera's look (`byoc dataset --look 1`) against none, trained alone and tested on
# other faces' plain renders: five ARKit faces, 2,000 renders each (the same seed, so the
# same expressions both ways), an adapter per face and look trained with
# `--mediapipe-prior 0`, each scored on every face's plain test renders with the prior at 0
# and at 0.5. README: "The camera's look". (Not timed from scratch: ten 2,000-render
# datasets, ten adapters, a hundred evaluations.)
# (The face-library half of the README's A/B is `make transfer` with the default changed
# to 1 in `Augment::default`.)
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
W=${W:-out/look_ab}
mkdir -p "$W"
FIVE="astronaut obama obama2 biden group_man"
for f in $FIVE; do
  for look in 0 1; do
    d=$W/${f}_look$look
    [ -f "$d/manifest.json" ] || $BIN dataset --character "${GLB[$f]}" --n 2000 --seed 5 --look $look --out "$d" > "$d.log"
    [ -f "$d.byoc" ] || $BIN train --dataset "$d" --out "$d.byoc" --mediapipe-prior 0 > "$d.train.log"
  done
done
for look in 0 1; do
  for a in $FIVE; do
    for b in $FIVE; do
      $BIN eval --adapter "$W/${a}_look$look.byoc" --dataset "$W/${b}_look0" --mediapipe-prior 0,0.5 --json 2>/dev/null | tail -1 > "$W/eval_${look}_${a}_$b.json"
    done
  done
done
FIVE="$FIVE" W="$W" .cache/venv/bin/python - <<'PY'
import json, os
faces, w = os.environ["FIVE"].split(), os.environ["W"]
for look in (0, 1):
    for k, prior in enumerate((0, 0.5)):
        own, other, key = [], [], []
        for a in faces:
            for b in faces:
                m = json.load(open(f"{w}/eval_{look}_{a}_{b}.json"))["mediapipe_prior"][k]["metrics"]
                (own if a == b else other).append(m["ratio"])
                if a != b:
                    key.append(m["key_r"])
        print(f"look {look}, prior {prior}: own {sum(own) / len(own):.3f}, other {sum(other) / len(other):.3f} (worst {max(other):.2f}), key r on other faces {sum(key) / len(key):.3f}")
PY
