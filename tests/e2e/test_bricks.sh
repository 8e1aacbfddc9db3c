# Bricks (contract, "Bricks for one huge volume"): `voxwarp warp ... --brick K/N` for every
# K, then `voxwarp merge`, gives the very file the unsplit warp writes (byte for byte but
# for the random UUID OpenVDB writes into every file header, and voxel for voxel by
# vw_ref compare --tol 0), also for a warp defined forward (FFD, inverted by Newton); the
# parts share out the output voxels (their active counts add up to the whole); merge
# refuses parts that do not make one warp.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make fog-sphere fog.vdb --radius 1.2 --voxel 0.05
"$VW_REF" make levelset-sphere ls.vdb --radius 0.8 --voxel 0.05
"$VW_REF" make multi multi.vdb
"$VW_REF" make vec3 vec.vdb
affine_scene rot.json "[[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1.3,0.047]]"
cat > bend.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "segment", "source": {"from": [-1, 0, 0], "to": [0, 0, 0]},
                      "target": {"from": [-1, 0.3, 0], "to": [0, 0, 0]}},
  {"kind": "segment", "source": {"from": [0, 0, 0], "to": [1, 0, 0]},
                      "target": {"from": [0, 0, 0], "to": [1.2, 0.4, 0.1]}},
  {"kind": "point", "source": {"origin": [0, -1, 0]}, "target": {"origin": [0, -1.1, 0.05]}}]}]}
JSON
echo '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}' > identity.json
# a warp defined forward, inverted by Newton in the engine
cat > ffd.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "ffd", "basis": "bernstein", "lattice": {"origin": [-1.3, -1.3, -1.3],
  "u": [2.6, 0, 0], "v": [0, 2.6, 0], "w": [0, 0, 2.6], "count": [2, 2, 2]},
  "points": [[-1.3, -1.3, -1.3], [-1.3, -1.3, 1.3], [-1.3, 1.3, -1.3], [-1.3, 1.3, 1.6],
             [1.3, -1.3, -1.3], [1.6, -1.3, 1.3], [1.3, 1.3, -1.3], [1.5, 1.6, 1.4]]}]}
JSON

# the OpenVDB header: magic (8), file version (4), library version (8), offsets flag (1),
# then the UUID as 36 characters
same_file() { cmp -s <(head -c 21 "$1") <(head -c 21 "$2") && cmp -s <(tail -c +58 "$1") <(tail -c +58 "$2"); }
active() { "$VOXWARP" warp identity.json "$1" /dev/null 2>/dev/null; }
stat_active() { sed -n 's/.*"voxels_active_out": \([0-9]*\).*/\1/p' "$1"; }

for input in fog ls multi vec; do
  for scene in rot bend $([ $input = fog ] && echo ffd); do
    "$VOXWARP" warp $scene.json $input.vdb whole.vdb --quiet --stats whole.json
    for n in $([ $input = fog ] && echo 1) 3; do
      parts="" sum=0
      for k in $(seq 1 $n); do
        "$VOXWARP" warp $scene.json $input.vdb part$k.vdb --brick $k/$n --quiet --threads $k \
          --stats part$k.json
        sum=$((sum + $(stat_active part$k.json)))
        parts="part$k.vdb $parts" # merged in reverse order
      done
      "$VOXWARP" merge merged.vdb $parts
      check "$input $scene $n bricks: merge = unsplit (bytes)" same_file merged.vdb whole.vdb
      check "$input $scene $n bricks: merge = unsplit (voxels)" "$VW_REF" compare merged.vdb whole.vdb --tol 0
      [ "$input" = fog ] && check "$input $scene $n bricks: the parts' active voxels add up ($sum)" \
        test "$sum" -eq "$(stat_active whole.json)"
    done
  done
done
# a brick that is empty (more bricks than output blocks along the axis) still merges
"$VOXWARP" warp rot.json fog.vdb whole.vdb --quiet
parts=""
for k in $(seq 1 9); do
  "$VOXWARP" warp rot.json fog.vdb p$k.vdb --brick $k/9 --quiet; parts="$parts p$k.vdb"
done
"$VOXWARP" merge merged9.vdb $parts
check "9 bricks (some empty): merge = unsplit" same_file merged9.vdb whole.vdb
# a scene that moves nothing: part 1 holds the grids, the merge is the input
"$VOXWARP" warp identity.json fog.vdb i1.vdb --brick 1/2 --quiet
"$VOXWARP" warp identity.json fog.vdb i2.vdb --brick 2/2 --quiet
"$VOXWARP" warp identity.json fog.vdb iwhole.vdb --quiet
"$VOXWARP" merge imerged.vdb i2.vdb i1.vdb
check "identity: merge = unsplit" same_file imerged.vdb iwhole.vdb

# bad requests: one line, exit 2, nothing written
"$VOXWARP" warp rot.json fog.vdb q1.vdb --brick 1/3 --quiet
"$VOXWARP" warp rot.json fog.vdb q2.vdb --brick 2/3 --quiet
"$VOXWARP" warp rot.json fog.vdb q3.vdb --brick 3/3 --quiet
"$VOXWARP" warp bend.json fog.vdb other3.vdb --brick 3/3 --quiet
"$VOXWARP" warp rot.json ls.vdb ls3.vdb --brick 3/3 --quiet
expect_error "--brick 0/3" 2 'brick "0/3"' out.vdb "$VOXWARP" warp rot.json fog.vdb out.vdb --brick 0/3
expect_error "--brick 4/3" 2 'brick "4/3"' out.vdb "$VOXWARP" warp rot.json fog.vdb out.vdb --brick 4/3
expect_error "--brick x" 2 'brick "x"' out.vdb "$VOXWARP" warp rot.json fog.vdb out.vdb --brick x
expect_error "merge: a brick missing" 2 "brick 2/3 is missing" m.vdb "$VOXWARP" merge m.vdb q1.vdb q3.vdb
expect_error "merge: a brick twice" 2 "are both brick 1/3" m.vdb "$VOXWARP" merge m.vdb q1.vdb q2.vdb q1.vdb
expect_error "merge: a plain file" 2 "fog.vdb: not a brick" m.vdb "$VOXWARP" merge m.vdb q1.vdb q2.vdb fog.vdb
expect_error "merge: parts of another input" 2 "parts of different warps" m.vdb "$VOXWARP" merge m.vdb q1.vdb q2.vdb ls3.vdb
expect_error "merge: parts of another scene" 2 "parts of different warps" m.vdb "$VOXWARP" merge m.vdb q1.vdb q2.vdb other3.vdb
expect_error "merge: a missing file" 1 "nothere.vdb" m.vdb "$VOXWARP" merge m.vdb q1.vdb nothere.vdb
expect_error "merge: no parts" 2 "expected OUT.vdb PART.vdb" m.vdb "$VOXWARP" merge m.vdb
finish
