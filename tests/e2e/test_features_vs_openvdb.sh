# voxwarp warp --exact equals OpenVDB's tools::GridResampler driven by a functor that
# computes the contract's feature mapping (tests/reference/ref_mapping.cpp, written from
# the contract, not from voxwarp's code), voxel for voxel; the default (approximated) mode
# stays within its tolerance of it.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make smooth-fog fog.vdb --radius 1 --voxel 0.05
# The example scenes are in "space": "bbox" units; the reference reads world coordinates, so
# they are turned into world here by the contract's rule, on the fog's box (the cells of its
# active voxels: voxels at index i span [i - 1/2, i + 1/2]): world = c + L (u - 1/2) for
# points, L v for vectors and lengths (weight a).
"$VW_REF" info fog.vdb > fog_info.json
to_world() { python3 - "$1" fog_info.json <<'PY'
import json, sys
scene = json.load(open(sys.argv[1]))
g = json.load(open(sys.argv[2]))["grids"][0]
(lo, hi), h = g["index_bbox"], g["voxel_size"][0]
wlo = [(i - 0.5) * h for i in lo]; whi = [(i + 0.5) * h for i in hi]
L = max(b - a for a, b in zip(wlo, whi)); c = [(a + b) / 2 for a, b in zip(wlo, whi)]
pt = lambda u: [c[k] + L * (u[k] - 0.5) for k in range(3)]
vec = lambda u: [L * x for x in u]
for w in scene["warps"]:
    if w.pop("space", "world") != "bbox": continue
    for holder in [w] + w.get("features", []):
        if "weight" in holder and "a" in holder["weight"]: holder["weight"]["a"] *= L
    for f in w.get("features", []):
        for side in ("source", "target"):
            f[side] = {k: pt(v) if k in ("origin", "from", "to") else vec(v) for k, v in f[side].items()}
json.dump(scene, sys.stdout)
PY
}
for scene in pull-points bend-segments twist-rectangles squash-boxes; do
  # the reference implements the perpendicular rule only
  sed 's/"global"/"perpendicular"/' "$VW_SRC/scenes/$scene.json" > $scene.json
  to_world $scene.json > ${scene}_world.json
  "$VW_REF" resample ${scene}_world.json fog.vdb ref.vdb
  "$VOXWARP" warp $scene.json fog.vdb exact.vdb --exact --quiet
  check "$scene: --exact = GridResampler" "$VW_REF" compare exact.vdb ref.vdb --tol 1e-5
  "$VOXWARP" warp $scene.json fog.vdb approx.vdb --quiet
  check "$scene: default mode within tolerance of GridResampler" "$VW_REF" compare approx.vdb ref.vdb --tol 0.05 --max-mismatch 200
done
# The other samplers, on a scene of every kind with generic coordinates (the example
# scenes' round numbers put mapped points exactly on x.5, where round() then depends on
# the last bit of rounding in either implementation).
cat > generic.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "features", "weight": {"a": 0.0713, "b": 2.3, "p": 0.4}, "features": [
 {"kind": "point", "source": {"origin": [0.0137, 0.0211, 0.9133]}, "target": {"origin": [0.0291, 0.1173, 1.2219]}},
 {"kind": "segment", "source": {"from": [-0.0131, -0.9717, 0.0173], "to": [0.0219, 0.0113, -0.0071]},
                     "target": {"from": [-0.0131, -0.9717, 0.0173], "to": [0.2617, 0.0313, 0.0129]}},
 {"kind": "rectangle", "source": {"origin": [-0.8113, 0.4171, -0.3917], "u": [0.5131, 0.0137, 0], "v": [0, 0.0119, 0.6173]},
                       "target": {"origin": [-0.9219, 0.5313, -0.3917], "u": [0.4917, -0.1013, 0.0311], "v": [0, 0.0119, 0.6173]}},
 {"kind": "box", "source": {"origin": [0.3113, -0.6171, -0.4119], "u": [0.4117, 0, 0], "v": [0, 0.3913, 0], "w": [0, 0, 0.5171]},
                 "target": {"origin": [0.3517, -0.7013, -0.4119], "u": [0.4917, 0.0313, 0], "v": [0, 0.3313, 0], "w": [0.0211, 0, 0.5171]}}]}]}
JSON
for sampler in point linear quadratic; do
  "$VW_REF" resample generic.json fog.vdb ref_$sampler.vdb --sampler $sampler
  "$VOXWARP" warp generic.json fog.vdb exact_$sampler.vdb --exact --sampler $sampler --quiet
  check "generic scene: --exact --sampler $sampler = GridResampler" "$VW_REF" compare exact_$sampler.vdb ref_$sampler.vdb --tol 1e-5
done
finish
