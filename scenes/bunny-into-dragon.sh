#!/usr/bin/env bash
# The morph of docs/morph.md's picture strip: the Stanford bunny's fog into the Stanford
# dragon's (tests/data/fetch-meshes) with one box feature from the bunny's bbox to the
# dragon's, 5 frames at the default output transform, each rendered by `voxwarp preview`
# (along z) and put side by side: docs/pictures/bunny-into-dragon.png.
# Usage: scenes/bunny-into-dragon.sh [BUILD_DIR]   (default build)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$(cd "${1:-$root/build}" && pwd)"
bash "$root/tests/data/fetch-meshes"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
cache="$root/tests/data/cache"
for v in bunny dragon; do "$build/tests/reference/vw_ref" info "$cache/${v}_fog.vdb" > $v.json; done
python3 - <<'PY'
import json
def box(name):
    g = json.load(open(name + '.json'))['grids'][0]
    dx, (lo, hi) = g['voxel_size'][0], g['index_bbox']
    o = [(l - 0.5) * dx for l in lo]
    e = [(h - l + 1) * dx for l, h in zip(lo, hi)]
    return {"origin": o, "u": [e[0], 0, 0], "v": [0, e[1], 0], "w": [0, 0, e[2]]}
json.dump({"voxwarp": 1, "warps": [{"type": "features", "features": [
    {"kind": "box", "source": box('bunny'), "target": box('dragon')}]}]}, open('box.json', 'w'), indent=1)
PY
"$build/voxwarp" morph box.json "$cache/bunny_fog.vdb" "$cache/dragon_fog.vdb" 'bd_#.vdb' --frames 5 --quiet
for k in 1 2 3 4 5; do "$build/voxwarp" preview bd_$k.vdb bd_$k.png --quiet; done
python3 "$root/scenes/png_strip.py" "$root/docs/pictures/bunny-into-dragon.png" 3 bd_1.png bd_2.png bd_3.png bd_4.png bd_5.png
echo "wrote docs/pictures/bunny-into-dragon.png"
