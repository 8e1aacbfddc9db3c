# voxwarp map and the "field" warp (§7.1 precomputed deformations): the map's displacements
# against the scene's own mapping (vw_ref map-check, the contract's inverse mapping or the
# forward definition), the map's domain against the warp's output, a field warp against the
# warp it was made from and against OpenVDB's GridTransformer, maps applied to other grids,
# "scale", and bad input.
source "$VW_SRC/tests/e2e/lib.sh"

"$VW_REF" make fog-sphere fog.vdb --voxel 0.1 --radius 1.6
"$VW_REF" make vec3 vec.vdb --voxel 0.1 --radius 1.6
info_count() { # info_count FILE GRID -> active voxels
  "$VW_REF" info "$1" | python3 -c 'import json,sys; g=[g for g in json.load(sys.stdin)["grids"] if g["name"]==sys.argv[1]]; print(g[0]["active_voxels"] if g else -1)' "$2"
}
cat > features.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "point", "source": {"origin": [0.2, 0.1, 0.0]}, "target": {"origin": [0.45, 0.2, -0.1]}},
  {"kind": "segment", "source": {"from": [-1, -0.8, 0], "to": [-1, 0.8, 0]},
   "target": {"from": [-0.9, -0.8, 0.1], "to": [-1.2, 0.7, 0]}}]}]}
JSON
affine_scene shift.json "[[1,0,0,0.137],[0,1,0,-0.213],[0,0,1,0.0571]]"
affine_scene shift2.json "[[1,0,0,0.274],[0,1,0,-0.426],[0,0,1,0.1142]]"
affine_scene turn.json "[[0.95,-0.31,0,0.05],[0.31,0.95,0,-0.02],[0,0,1.1,0.03]]"
printf '{"voxwarp":1,"warps":[{"type":"twist","origin":[0,0,0],"axis":[0,1,0],"rate":0.4}]}\n' > twist.json
field() { # field SCENE MAP [extra JSON members]
  printf '{"voxwarp": 1, "warps": [{"type": "field", "file": "%s"%s}]}\n' "$2" "${3:-}" > "$1"
}

# the map of each scene says what the scene's mapping says, voxel by voxel
for s in features turn; do
  "$VOXWARP" map "$s.json" fog.vdb "map_$s.vdb" --exact --quiet
  check "map of $s --exact: y + v is the contract's inverse mapping x(y) (1e-4 voxels)" \
    "$VW_REF" map-check "$s.json" "map_$s.vdb" --voxel 0.1 --max-error 1e-4
  "$VOXWARP" map "$s.json" fog.vdb "map_${s}_default.vdb" --quiet
  check "map of $s by default: within the tolerance (0.1 voxels)" \
    "$VW_REF" map-check "$s.json" "map_${s}_default.vdb" --voxel 0.1 --max-error 0.1
done
"$VOXWARP" map twist.json fog.vdb map_twist.vdb --exact --quiet
check "map of a twist (defined forward) --exact: F(y + v) = y (1e-3 voxels)" \
  "$VW_REF" map-check twist.json map_twist.vdb --voxel 0.1 --max-error 1e-3 --forward

# its domain is the warp's output; its metadata says what it holds
"$VOXWARP" warp features.json fog.vdb warped_features.vdb --exact --quiet
a=$(info_count map_features.vdb displacement) b=$(info_count warped_features.vdb density)
check "the map is active exactly where the warp's output is ($a, $b voxels)" [ "$a" = "$b" -a "$a" -gt 0 ]
check "the map's metadata names what it holds" \
  bash -c '"$1" info "$2" | grep -q "voxwarp_map"' _ "$VW_REF" map_features.vdb

# applying a map is applying the warp it was made from
for s in features turn twist; do
  field "f_$s.json" "map_$s.vdb"
  "$VOXWARP" warp "f_$s.json" fog.vdb "via_$s.vdb" --quiet
  "$VOXWARP" warp "$s.json" fog.vdb "direct_$s.vdb" --exact --quiet
  check "field(map of $s) = the $s warp itself" \
    "$VW_REF" compare "via_$s.vdb" "direct_$s.vdb" --tol 1e-4 --max-mismatch 8
done
"$VW_REF" resample turn.json fog.vdb ref_turn.vdb
check "field(map of an affine scene) = OpenVDB's BoxSampler resampling of that scene" \
  "$VW_REF" compare via_turn.vdb ref_turn.vdb --tol 1e-4

# made once, applied to another file on the same transform: its density and its velocity,
# turned by the map's local Jacobian like by the warp
"$VOXWARP" map turn.json vec.vdb map_vec.vdb --exact --quiet
field f_vec.json map_vec.vdb
"$VOXWARP" warp f_vec.json vec.vdb via_vec.vdb --quiet
"$VOXWARP" warp turn.json vec.vdb direct_vec.vdb --exact --quiet
check "a map applied to a file with a velocity grid = the warp (velocity turned)" \
  "$VW_REF" compare via_vec.vdb direct_vec.vdb --tol 1e-3 --max-mismatch 16

# "scale": a shift's map at scale 2 is the doubled shift (the map made on a larger sphere on
# the same transform, so that it covers where the doubled shift takes the smaller one)
"$VW_REF" make fog-sphere big.vdb --voxel 0.1 --radius 2.2
"$VOXWARP" map shift.json big.vdb map_shift.vdb --quiet
field f_shift2.json map_shift.vdb ', "scale": 2'
"$VOXWARP" warp f_shift2.json fog.vdb via_shift2.vdb --quiet
"$VW_REF" transform shift2.json fog.vdb ref_shift2.vdb
check "\"scale\": 2 on a shift's map = the doubled shift (GridTransformer)" \
  "$VW_REF" compare via_shift2.vdb ref_shift2.vdb --tol 1e-4 --max-mismatch 8

# beyond the map there is no preimage: the smaller sphere's map leaves the larger sphere's
# outer shell empty; "outside": "identity" keeps it, unwarped
"$VOXWARP" map shift.json fog.vdb map_small.vdb --quiet
field f_small.json map_small.vdb
field f_small_id.json map_small.vdb ', "outside": "identity"'
"$VOXWARP" warp f_small.json big.vdb small_on_big.vdb --quiet
"$VOXWARP" warp f_small_id.json big.vdb small_on_big_id.vdb --quiet
leaves() { "$VW_REF" info "$1" | python3 -c 'import json,sys; print(sum(g["leaf_count"] + g["active_tiles"] for g in json.load(sys.stdin)["grids"]) * 512)'; }
a=$(info_count small_on_big.vdb density) b=$(leaves map_small.vdb)
c=$(info_count small_on_big_id.vdb density) d=$(info_count big.vdb density)
check "a map applied beyond its domain: output only inside the map's leaves and tiles ($a <= $b voxels)" [ "$a" -le "$b" -a "$a" -gt 0 -a "$a" -lt "$d" ]
check "\"outside\": \"identity\": the rest of the larger sphere kept ($c voxels, input $d)" [ "$c" -gt "$a" -a "$c" -ge "$d" ]

# bad input: one line, exit 2, nothing written
field missing.json no_such_map.vdb
expect_error "a field warp whose file is missing" 2 "warps\[0\].file" out.vdb \
  "$VOXWARP" warp missing.json fog.vdb out.vdb
field novec.json fog.vdb
expect_error "a field warp on a file with no vec3 grid" 2 "no vec3 grid" out.vdb \
  "$VOXWARP" warp novec.json fog.vdb out.vdb
field notvec.json vec.vdb ', "grid": "density"'
expect_error "a field warp naming a float grid" 2 "not a vec3 grid" out.vdb \
  "$VOXWARP" warp notvec.json fog.vdb out.vdb
field twovec.json vec.vdb ', "grid": "nope"'
expect_error "a field warp naming a grid the file lacks" 2 "no grid named \"nope\"" out.vdb \
  "$VOXWARP" warp twovec.json fog.vdb out.vdb
expect_error "map --preview" 2 "preview" m.vdb \
  "$VOXWARP" map turn.json fog.vdb m.vdb --preview p.png
expect_error "map with a missing input" 1 "nothing.vdb" m.vdb \
  "$VOXWARP" map turn.json nothing.vdb m.vdb
finish
