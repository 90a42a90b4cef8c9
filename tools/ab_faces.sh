# Sourced by the A/B scripts in tools/ (run from the repository's top): the binary, the seven
# ARKit faces they train on (`FACES`, their files in `GLB`) and the captured take.
export BYOC_HOME=$PWD/.cache/byoc
BIN=${BIN:-target/release/byoc}  # another build to compare: BIN=path/to/byoc
FACES="astronaut obama obama2 group_man group_woman_left group_woman_right biden"
CH=Samples~/Characters
declare -A GLB=([astronaut]=$CH/astronaut_arkit52.glb [obama]=$CH/obama_arkit52.glb [obama2]=$CH/obama2_arkit52.glb [group_man]=.cache/faces/group_man_arkit52.glb [group_woman_left]=.cache/faces/group_woman_left_arkit52.glb [group_woman_right]=.cache/faces/group_woman_right_arkit52.glb [biden]=out/transfer/faces/biden_arkit52.glb)
TAKE=$BYOC_HOME/samples/performance/facecap.glb
# biden's face is made by `make transfer`; made here when a script runs before it
[ -f out/transfer/faces/biden_arkit52.glb ] || { mkdir -p out/transfer/faces && $BIN character make --photo "$BYOC_HOME/samples/photos/biden.jpg" --topology arkit52 --name biden_arkit52 --out out/transfer/faces/biden_arkit52.glb >&2; }
