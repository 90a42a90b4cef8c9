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

.cache/venv/bin/python - "$W" <<'PY'
import json, sys, statistics as st, glob, os
w = sys.argv[1]
def take(rows):
    out, beat = {}, 0
    fl = {r["frames"]: r["metrics"] for r in rows if r["reader"] == "MediaPipe FaceLandmarker"}
    for row in rows:
        if row["reader"].endswith("adapter") and "2nd" not in row["frames"]:
            m = row["metrics"]
            where = "head" if "head" in row["frames"] else "character"
            out.setdefault(where, []).append((m["ratio"], m["mean_r"]))
            f = fl[row["frames"]]
            beat += where == "head" and m["ratio"] < f["ratio"] and m["mean_r"] > f["mean_r"]
    return "  ".join(f"take on {k} {st.mean(a for a, _ in v):.3f} r {st.mean(b for _, b in v):.3f}" for k, v in sorted(out.items())) + f"  beat FaceLandmarker on the head {beat}"
for out in ["alone_plain", "alone_mirror"]:
    faces = sorted(os.path.basename(p)[2:-5] for p in glob.glob(f"{w}/{out}/p_*.json"))
    cell = lambda a, d: json.load(open(f"{w}/{out}/d_{a}_{d}.json"))["mediapipe_prior"][0]["metrics"]
    own = [cell(a, a)["ratio"] for a in faces]
    oth = [cell(a, d)["ratio"] for a in faces for d in faces if a != d]
    kr = [cell(a, d)["key_r"] for a in faces for d in faces if a != d]
    rows = [r for a in faces for r in json.load(open(f"{w}/{out}/p_{a}.json"))["mediapipe_prior"][0]["performance"]["rows"]]
    print(f"{out:16} own {st.mean(own):.3f} other {st.mean(oth):.3f} (worst {max(oth):.2f}) key r {st.mean(kr):.3f}  {take(rows)}")
for name in ["transfer_plain", "transfer_mirror"]:
    d = json.load(open(f"{w}/{name}.json"))["face_library"]
    m = d["matrix"]; n = len(m)
    own = [m[i][i]["ratio"] for i in range(n)]
    oth = [m[i][j]["ratio"] for i in range(n) for j in range(n) if i != j]
    kr = [m[i][j]["key_r"] for i in range(n) for j in range(n) if i != j]
    print(f"{name:16} own {st.mean(own):.3f} other {st.mean(oth):.3f} (worst {max(oth):.2f}) key r {st.mean(kr):.3f}  {take(d['performance']['rows'])}")
PY
