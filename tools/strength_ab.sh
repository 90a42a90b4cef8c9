#!/bin/bash
# Four ideas for reading other faces and real takes better, each against the default of the
# same run, for the sample astronaut (ARKit-52) trained as `byoc adapt` trains it (its
# renders and the face library), behind the experiment switches of this commit:
#   busy      BYOC_EXP_BUSY=1:0.4:2  denser renders: a resting tone on most channels and up
#             to two more expression atoms per sample (a real take's frames hold ~23
#             channels above 0.1, the default sampler's ~9)
#   nodepth   BYOC_EXP_ZW=0          the adapter ignores the landmarks' depth
#   noise     BYOC_EXP_NOISE=0.5     Gaussian noise on the adapter's inputs while training
#   strength  BYOC_EXP_GAINS=FILE    every sample face made with each blendshape as strong
#             (landmark motion at full weight) as the captured take's artist-made head's,
#             gains clamped to [0.25, 3] and shared by left and right; the face library and
#             the test faces are made the same way
# Scored on obama, obama2 and biden (2,000 renders each, faces the library does not hold;
# their renders from each arm's own faces) at the MediaPipe prior 0 and 0.5, with the
# per-channel calibration ceiling of tools/calibration_ceiling.py at prior 0, and on the
# captured take played on the astronaut and on its own head. Needs `make demo` first.
set -euo pipefail
cd "$(dirname "$0")/.."
. tools/ab_faces.sh
W=${W:-out/strength_ab}
PY=.cache/venv/bin/python
P=$BYOC_HOME/samples
mkdir -p "$W"

# the faces of one arm: the sample ones as they are, or all made again with gains
faces() {
  local dir=$1 gains=$2
  mkdir -p "$dir/chars"
  for x in astronaut:photos/astronaut.png obama:photos/obama.jpg obama2:photos/obama2.jpg biden:photos/biden.jpg \
           group_man:portraits/group_man.png group_woman_left:portraits/group_woman_left.png group_woman_right:portraits/group_woman_right.png; do
    local n=${x%%:*} f=${x#*:}
    [ -f "$dir/chars/${n}_arkit52.glb" ] || BYOC_EXP_GAINS=$gains $BIN character make --photo "$P/$f" --topology arkit52 --name "${n}_arkit52" --out "$dir/chars/${n}_arkit52.glb" > /dev/null
  done
  [ -f "$dir/faces/.done" ] || { $BIN faces --out "$dir/faces" "$dir/chars/astronaut_arkit52.glb" "$dir/chars"/group_*_arkit52.glb > "$dir/faces.log" 2>&1 && touch "$dir/faces/.done"; }
}

# one arm: train (with the given environment), then score
arm() {
  local name=$1 chars=$2 faces=$3; shift 3
  local d=$W/$name
  mkdir -p "$d"
  [ -f "$d/astronaut.byoc" ] || env "$@" $BIN adapt --character "$chars/astronaut_arkit52.glb" --faces "$faces" --out "$d/astronaut.byoc" --dataset-out "$d/own" > "$d/adapt.log" 2>&1
  for t in obama obama2 biden; do
    local test=$W/test_$(basename "$(dirname "$chars")")_$t
    [ -f "$test/manifest.json" ] || $BIN dataset --character "$chars/${t}_arkit52.glb" --n 2000 --seed 7 --out "$test" > /dev/null 2>&1
    $BIN eval --adapter "$d/astronaut.byoc" --dataset "$test" --mediapipe-prior 0 --predictions-out "$d/pred_$t.csv" --json 2>/dev/null | tail -n 1 > "$d/p0_$t.json"
    $BIN eval --adapter "$d/astronaut.byoc" --dataset "$test" --mediapipe-prior 0.5 --json 2>/dev/null | tail -n 1 > "$d/p5_$t.json"
  done
  $BIN eval --adapter "$d/astronaut.byoc" --performance "$TAKE" --character "$chars/astronaut_arkit52.glb" --mediapipe-prior 0,0.5 --json 2>/dev/null | tail -n 1 > "$d/take.json"
  $PY - "$d" "$name" <<'EOF'
import json, sys, subprocess
d, name = sys.argv[1], sys.argv[2]
m = lambda f: json.load(open(f"{d}/{f}.json"))
metrics = lambda f: m(f)["mediapipe_prior"][0]["metrics"]
own = [l for l in open(f"{d}/adapt.log") if "test MAE" in l][0].split("=")[1].split()[0]
cross = lambda p: "/".join(f"{metrics(f'{p}_{t}')['ratio']:.2f}" for t in ["obama", "obama2", "biden"])
r = lambda p: "/".join(f"{metrics(f'{p}_{t}')['mean_r']:.2f}" for t in ["obama", "obama2", "biden"])
ceil = subprocess.run([sys.executable, "tools/calibration_ceiling.py"] + [f"{d}/pred_{t}.csv" for t in ["obama", "obama2", "biden"]], capture_output=True, text=True).stdout.splitlines()[1:]
ceil = "/".join(l.split(": ", 1)[1].split(" / ")[2].split()[0] for l in ceil)
take = []
for part in m("take")["mediapipe_prior"]:
    rows = [x for x in part["performance"]["rows"] if x["reader"].endswith("adapter") and "2nd" not in x["frames"]]
    take.append(" ".join(f"{'own' if 'head' not in x['frames'] else 'head'} {x['metrics']['ratio']:.2f} r {x['metrics']['mean_r']:.2f}" for x in rows))
print(f"{name:9} own renders {own} | other faces, prior 0: {cross('p0')} r {r('p0')} (calibration ceiling {ceil}); prior 0.5: {cross('p5')} r {r('p5')} | take, prior 0: {take[0]}; prior 0.5: {take[1]}")
EOF
}

# the default faces: the samples and the library `make demo` built
base=$W/faces_default
mkdir -p "$base"
[ -e "$base/chars" ] || { mkdir -p "$base/chars"; cp Samples~/Characters/{astronaut,obama,obama2}_arkit52.glb .cache/faces/group_*_arkit52.glb "$base/chars/"; cp out/transfer/faces/biden_arkit52.glb "$base/chars/"; }
arm default "$base/chars" "$BYOC_HOME/faces"
arm busy "$base/chars" "$BYOC_HOME/faces" BYOC_EXP_BUSY=1:0.4:2
arm nodepth "$base/chars" "$BYOC_HOME/faces" BYOC_EXP_ZW=0
arm noise "$base/chars" "$BYOC_HOME/faces" BYOC_EXP_NOISE=0.5

# gains: each blendshape's landmark motion on the take's head over the astronaut's
strong=$W/faces_strength
mkdir -p "$strong"
[ -f "$W/head/manifest.json" ] || $BIN dataset --character "$TAKE" --topology arkit --n 20 --out "$W/head" > /dev/null 2>&1
$PY - "$W/default/own" "$W/head" "$strong/gains.json" <<'EOF'
import json, re, sys
import numpy as np
def motions(d):
    names = json.load(open(f"{d}/manifest.json"))["topology"]
    m = np.fromfile(f"{d}/motions.f32", "<f4").reshape(len(names), -1)
    return dict(zip(names, np.linalg.norm(m, axis=1)))
arkit = lambda n: (lambda s: s[0].lower() + s[1:])(re.sub(r"_R$", "Right", re.sub(r"_L$", "Left", n.split(".")[-1])))
ours = motions(sys.argv[1])
head = {arkit(k): v for k, v in motions(sys.argv[2]).items()}
g = {k: float(np.clip(head[k] / v, 0.25, 3.0)) for k, v in ours.items() if head.get(k, 0) > 0 and v > 0}
for k in [k for k in g if k.endswith("Left") and k[:-4] + "Right" in g]:
    g[k] = g[k[:-4] + "Right"] = float(np.sqrt(g[k] * g[k[:-4] + "Right"]))
json.dump({k: round(v, 3) for k, v in sorted(g.items())}, open(sys.argv[3], "w"), indent=1)
print("gains: " + ", ".join(f"{k} {v:.2f}" for k, v in sorted(g.items())))
EOF
faces "$strong" "$PWD/$strong/gains.json"
arm strength "$strong/chars" "$strong/faces"
