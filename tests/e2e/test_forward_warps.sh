# Warps defined forward (ffd, twist, taper, bend), inverted by the engine, checked against their
# own forward definitions (vw_ref forward-check, written from the contract): a coordinate
# volume (float grids x, y, z holding world coordinates, reproduced exactly by trilinear
# sampling) is warped, and at every output voxel y the input point x it sampled must satisfy
# |F(x) − y| <= 1e-3 voxels with --exact, and within the tolerance by default. Plus: an FFD
# whose control points are an affine image of the rest lattice equals the affine warp
# (vw_ref resample, OpenVDB's resampler); an undeformed lattice returns the input unchanged;
# "invert": true on a twist undoes the twist; a whole-volume fold is refused.
source "$VW_SRC/tests/e2e/lib.sh"

"$VW_REF" make-coords coords.vdb --voxel 0.1 --half 1.8
cat > ffd.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "ffd", "lattice": {"origin": [-1.5, -1.5, -1.5],
 "u": [3, 0, 0], "v": [0, 3, 0], "w": [0, 0, 3], "count": [3, 3, 3]}, "points": [
 [-1.5,-1.5,-1.5],[-1.5,-1.5,0],[-1.5,-1.5,1.5],[-1.5,0,-1.5],[-1.5,0,0],[-1.5,0,1.5],
 [-1.5,1.5,-1.5],[-1.5,1.5,0],[-1.5,1.5,1.5],[0,-1.5,-1.5],[0,-1.5,0],[0,-1.5,1.5],
 [0,0,-1.5],[0.3,0.4,0.1],[0,0,1.5],[0,1.5,-1.5],[0,1.9,0],[0,1.5,1.5],
 [1.5,-1.5,-1.5],[1.5,-1.5,0],[1.5,-1.5,1.5],[1.5,0,-1.5],[1.5,0,0],[1.5,0,1.5],
 [1.5,1.5,-1.5],[1.5,1.5,0],[1.5,1.5,1.5]]}]}
JSON
printf '{"voxwarp":1,"warps":[{"type":"twist","origin":[0,0,0],"axis":[0,1,0],"rate":0.4}]}\n' > twist.json
printf '{"voxwarp":1,"warps":[{"type":"taper","origin":[0,0,0],"axis":[0,0,1],"rate":0.25}]}\n' > taper.json
printf '{"voxwarp":1,"warps":[{"type":"bend","origin":[0,-0.5,0],"axis":[0,1,0],"toward":[1,0,0],"rate":0.25,"range":[0,1.5]}]}\n' > bend.json
printf '{"voxwarp":1,"warps":[{"type":"twist","origin":[0,0,0],"axis":[0,1,0],"rate":0.3},{"type":"affine","matrix":[[1,0,0,0.2],[0,1,0,0],[0,0,1,0]]}]}\n' > stack.json

for s in ffd twist taper bend stack; do
  for mode in exact default; do
    flag=""; limit=0.001
    [ "$mode" = exact ] && flag="--exact"
    [ "$mode" = default ] && limit=0.1
    "$VOXWARP" warp "$s.json" coords.vdb "c_${s}_$mode.vdb" $flag --quiet --stats "s_${s}_$mode.json"
    check "$s ($mode): |F(x) - y| <= $limit voxels at every output voxel" \
      "$VW_REF" forward-check "$s.json" "c_${s}_$mode.vdb" --voxel 0.1 --half 1.8 --max-error "$limit"
  done
done
check "--stats reports the inversion (solves, unresolved, folded, residual)" \
  python3 -c 'import json,sys; s=json.load(open("s_ffd_exact.json"))["inverse"]; sys.exit(0 if s["solves"]>0 and s["unresolved_voxels"]==0 and s["max_residual_voxels"]<1e-3 else 1)'

# the taper's far side (1 + R h <= 0, h <= -4) lies outside the coordinate cube: no voxel is
# unresolved here; a steeper taper leaves the cube's far end unmapped, and says so
printf '{"voxwarp":1,"warps":[{"type":"taper","origin":[0,0,0],"axis":[0,0,1],"rate":0.6}]}\n' > steep.json
"$VOXWARP" warp steep.json coords.vdb c_steep.vdb --quiet --stats s_steep.json
check "a steep taper: output voxels without a preimage are counted and left inactive" \
  python3 -c 'import json,sys; s=json.load(open("s_steep.json"))["inverse"]; sys.exit(0 if s["unresolved_voxels"]>0 else 1)'
check "a steep taper: the voxels that do map satisfy F(x) = y" \
  "$VW_REF" forward-check steep.json c_steep.vdb --voxel 0.1 --half 1.8 --max-error 0.1

# an FFD made from an affine map of its rest lattice is that affine map (inside the lattice)
python3 - <<'PY'
import json
M = [[1.1, 0.2, 0.0, 0.05], [0.0, 0.9, 0.1, -0.1], [0.1, 0.0, 1.05, 0.02]]
pts = []
for i in range(3):
    for j in range(3):
        for k in range(3):
            p = [-3 + 3 * i, -3 + 3 * j, -3 + 3 * k]
            pts.append([sum(M[r][c] * p[c] for c in range(3)) + M[r][3] for r in range(3)])
lat = {"origin": [-3, -3, -3], "u": [6, 0, 0], "v": [0, 6, 0], "w": [0, 0, 6], "count": [3, 3, 3]}
json.dump({"voxwarp": 1, "warps": [{"type": "ffd", "lattice": lat, "points": pts}]}, open("ffd_affine.json", "w"))
json.dump({"voxwarp": 1, "warps": [{"type": "affine", "matrix": M}]}, open("affine.json", "w"))
rest = [[-3 + 3 * i, -3 + 3 * j, -3 + 3 * k] for i in range(3) for j in range(3) for k in range(3)]
json.dump({"voxwarp": 1, "warps": [{"type": "ffd", "lattice": lat, "points": rest}]}, open("ffd_rest.json", "w"))
PY
"$VW_REF" make smooth-fog fog.vdb --voxel 0.1 --radius 1.6
"$VOXWARP" warp ffd_affine.json fog.vdb fog_ffd.vdb --exact --quiet
"$VW_REF" resample affine.json fog.vdb fog_ref.vdb
check "an FFD of an affine lattice equals OpenVDB's resampling by the affine map (1e-4)" \
  "$VW_REF" compare fog_ffd.vdb fog_ref.vdb --tol 1e-4
"$VOXWARP" warp ffd_rest.json fog.vdb fog_rest.vdb --quiet
check "an undeformed lattice returns the input unchanged" "$VW_REF" compare fog_rest.vdb fog.vdb --tol 0

# "invert": true on the twist, after the twist, returns the input (to sampling error)
printf '{"voxwarp":1,"warps":[{"type":"twist","origin":[0,0,0],"axis":[0,1,0],"rate":0.4},{"type":"twist","origin":[0,0,0],"axis":[0,1,0],"rate":0.4,"invert":true}]}\n' > roundtrip.json
"$VOXWARP" warp roundtrip.json coords.vdb c_round.vdb --exact --quiet
printf '{"voxwarp":1,"warps":[]}\n' > none.json
check "a twist followed by its inverse is the identity on the coordinates (1e-3 voxels)" \
  "$VW_REF" forward-check none.json c_round.vdb --voxel 0.1 --half 1.8 --max-error 0.001

printf '{"voxwarp":1,"warps":[{"type":"taper","origin":[0,0,-10],"axis":[0,0,1],"rate":-0.2}]}\n' > folds.json
expect_error "a taper that folds the whole volume is refused, naming its rate" 2 \
  "folds.json: warps\[0\].rate: the taper folds the whole volume" out.vdb \
  "$VOXWARP" warp folds.json coords.vdb out.vdb
finish
