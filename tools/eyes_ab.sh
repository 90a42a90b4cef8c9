#!/bin/bash
# The sample faces' eyes, against the eyes they had (behind the experiment switches of this
# commit): each arm makes the seven ARKit-52 faces from their photos, renders the
# astronaut's and the three library portraits' datasets (6,000 each) and obama's, obama2's
# and biden's (3,000 each, seed 7), and reads them with tools/adapter_probe.py (the astronaut
# alone and with the three library faces; other faces: obama, obama2, biden), at the
# MediaPipe prior 0 and 0.5.
#   flat   BYOC_EXP_FLAT_EYES=1  each eye opening a fan of the photo's own eye (the eyes
#                                 before): gaze shapes move the lids, dragging its iris
#   eyes   (the default)          a socket lined with the eye's white and an iris disc
#                                 that the gaze shapes turn
#   iris   BYOC_EXP_IRIS=1        the same eyes, and the adapter's inputs hold the two iris
#                                 centres in place of two forehead landmarks
# Needs `make demo` first.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-target/release/byoc}
W=${W:-out/eyes_ab}
PY=.cache/venv/bin/python
export BYOC_HOME=${BYOC_HOME:-$PWD/.cache/byoc}
P=$BYOC_HOME/samples
arm() {
  local name=$1 chars_env=$2 data_env=$3 d=$W/$1
  mkdir -p "$d/chars"
  for x in astronaut:photos/astronaut.png obama:photos/obama.jpg obama2:photos/obama2.jpg biden:photos/biden.jpg \
           group_man:portraits/group_man.png group_woman_left:portraits/group_woman_left.png group_woman_right:portraits/group_woman_right.png; do
    local n=${x%%:*} f=${x#*:}
    [ -f "$d/chars/${n}_arkit52.glb" ] || env $chars_env $BIN character make --photo "$P/$f" --topology arkit52 --name "${n}_arkit52" --out "$d/chars/${n}_arkit52.glb" > /dev/null
  done
  for x in astronaut:6000:1 group_man:6000:1 group_woman_left:6000:1 group_woman_right:6000:1 obama:3000:7 obama2:3000:7 biden:3000:7; do
    IFS=: read -r n k s <<< "$x"
    [ -f "$d/data/${n}_arkit52_d/manifest.json" ] || env $data_env $BIN dataset --character "$d/chars/${n}_arkit52.glb" --n "$k" --seed "$s" --out "$d/data/${n}_arkit52_d" > /dev/null 2>&1
  done
  for prior in 0 0.5; do
    echo "$name, prior $prior:"
    $PY tools/adapter_probe.py base --data "$d/data" --prior $prior 2>/dev/null | sed 's/^/  /'
  done
}
arm flat BYOC_EXP_FLAT_EYES=1 X=0
arm eyes X=0 X=0
arm iris X=0 BYOC_EXP_IRIS=1
