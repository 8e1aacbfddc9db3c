# voxwarp morph: frame 1 is A and frame N is B; a ball at P morphed into a ball at Q by one
# point feature P -> Q sits at the in-between place with its mass; an identity morph of A
# with itself is A at every frame; level sets stay level sets; grids in one input only need
# a --missing rule; every time control and schedule ends on A and B; usage errors.
source "$(dirname "$0")/lib.sh"

"$VW_REF" make fog-sphere A.vdb --radius 1 --voxel 0.05 --center -1,0,0
"$VW_REF" make fog-sphere B.vdb --radius 1 --voxel 0.05 --center 1,0.5,0
cat > pq.json <<'EOF'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "point", "source": {"origin": [-1, 0, 0]}, "target": {"origin": [1, 0.5, 0]}}]}]}
EOF
"$VOXWARP" morph pq.json A.vdb B.vdb 'm_####.vdb' --frames 5 --quiet
check "five frames" test "$(ls m_*.vdb | wc -l)" -eq 5
check "frame 1 is A" "$VW_REF" compare m_0001.vdb A.vdb --tol 1e-4 --max-mismatch 10
check "frame 5 is B" "$VW_REF" compare m_0005.vdb B.vdb --tol 1e-4 --max-mismatch 10
info() { "$VW_REF" info "$1" > "$1.json"; }
# the ball's centre from its active index bbox (a sphere is symmetric), and its mass
centre() { python3 -c "
import json,sys
g = json.load(open(sys.argv[1] + '.json'))['grids'][0]
lo, hi = g['index_bbox']
print(' '.join('%.2f' % ((l + h) / 2 * g['voxel_size'][0]) for l, h in zip(lo, hi)), g['mass'])" "$1"; }
for f in A.vdb m_0002.vdb m_0003.vdb m_0004.vdb; do info "$f"; done
echo "A: $(centre A.vdb); frames 2-4: $(centre m_0002.vdb) | $(centre m_0003.vdb) | $(centre m_0004.vdb)"
near() { # near "X Y Z MASS" EX EY EZ: the centre within a voxel, the mass within 1e-4
  python3 -c "
import sys
x, y, z, m = map(float, sys.argv[1].split()); e = list(map(float, sys.argv[2:5])); m0 = float(sys.argv[5])
sys.exit(0 if max(abs(a - b) for a, b in zip((x, y, z), e)) <= 0.05 and abs(m - m0) <= 1e-4 * m0 else 1)" "$@"; }
mA=$(centre A.vdb | awk '{print $4}')
check "t = 1/4: the ball is a quarter of the way" near "$(centre m_0002.vdb)" -0.5 0.125 0 "$mA"
check "t = 1/2: the ball is half-way, (P+Q)/2" near "$(centre m_0003.vdb)" 0 0.25 0 "$mA"
check "t = 3/4: three quarters" near "$(centre m_0004.vdb)" 0.5 0.375 0 "$mA"
check "nothing but the frames is written" test "$(ls -a | grep -c vwtmp)" -eq 0

# A with itself and identity features: every frame is A
cat > id.json <<'EOF'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "point", "source": {"origin": [-1, 0, 0]}, "target": {"origin": [-1, 0, 0]}},
  {"kind": "segment", "source": {"from": [0, 0, 0], "to": [0, 1, 0]}, "target": {"from": [0, 0, 0], "to": [0, 1, 0]}}]}]}
EOF
"$VOXWARP" morph id.json A.vdb A.vdb 'id_%d.vdb' --frames 4 --blend opacity --quiet
for k in 1 2 3 4; do
  check "identity morph frame $k is A" "$VW_REF" compare "id_$k.vdb" A.vdb --tol 0
done

# every time control and schedule starts on A and ends on B
cat > turn.json <<'EOF'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "segment", "source": {"from": [-1.5, 0, 0], "to": [-0.5, 0, 0]}, "target": {"from": [1, 0, 0], "to": [1, 1, 0]}},
  {"kind": "point", "source": {"origin": [-1, 0.8, 0]}, "target": {"origin": [0.3, 0.5, 0]}, "strength": 0.5}]}]}
EOF
run3() { # run3 TIME_CONTROL SCHEDULE: a 3-frame morph that must start on A and end on B
  "$VOXWARP" morph turn.json A.vdb B.vdb "tc_$1_$2_#.vdb" --frames 3 --time-control "$1" --blend "$2" --quiet
  check "$1/$2: frame 1 is A" "$VW_REF" compare "tc_$1_$2_1.vdb" A.vdb --tol 1e-4 --max-mismatch 10
  check "$1/$2: frame 3 is B" "$VW_REF" compare "tc_$1_$2_3.vdb" B.vdb --tol 1e-4 --max-mismatch 10
}
for sched in smoothstep opacity; do run3 animate-targets $sched; done
for tc in animate-targets interpolate-d strength per-feature; do
  run3 $tc linear
  info "tc_${tc}_linear_2.vdb"
  echo "$tc, t = 1/2: $(centre tc_${tc}_linear_2.vdb)"
done
# the time controls are different animations
if "$VW_REF" compare tc_animate-targets_linear_2.vdb tc_interpolate-d_linear_2.vdb --tol 1e-3 >/dev/null; then
  bad "interpolate-d should differ from animate-targets for a turning feature"
else
  ok "interpolate-d differs from animate-targets for a turning feature"
fi
if "$VW_REF" compare tc_interpolate-d_linear_2.vdb tc_strength_linear_2.vdb --tol 1e-3 >/dev/null; then
  bad "strength (composition) should differ from interpolate-d (displacement)"
else
  ok "strength (composition method) differs from interpolate-d"
fi

# level sets: the in-between is a valid narrow band; the end frames are the inputs. (The
# balls' radii differ by 2 voxels, so the warped surfaces lie within each other's narrow
# band, as a morph's features are meant to arrange: see docs/morph.md.)
"$VW_REF" make levelset-sphere LA.vdb --center -1,0,0 --voxel 0.05 --radius 1.6
"$VW_REF" make levelset-sphere LB.vdb --center 1,0.5,0 --voxel 0.05 --radius 1.5
"$VOXWARP" morph pq.json LA.vdb LB.vdb 'ls_#.vdb' --frames 3 --quiet
info ls_2.vdb
check "level-set in-between is a valid level set" python3 -c "import json,sys; sys.exit(0 if json.load(open('ls_2.vdb.json'))['grids'][0]['valid_levelset'] else 1)"
check "level-set frame 1 is A" "$VW_REF" compare ls_1.vdb LA.vdb --tol 0
check "level-set frame 3 is B" "$VW_REF" compare ls_3.vdb LB.vdb --tol 0

# grids in one input only: a clear error, then each policy
"$VW_REF" make multi multi.vdb --center -1,0,0
"$VW_REF" make fog-sphere fog.vdb --radius 2 --voxel 0.1 --center 1,0.5,0
expect_error "a grid in A only needs --missing" 2 'grid "temperature" is in multi.vdb but not in fog.vdb' "mx_1.vdb" \
  "$VOXWARP" morph pq.json multi.vdb fog.vdb 'mx_#.vdb' --frames 3 --missing vel=a
expect_error "--missing b for a grid B lacks" 2 '--missing temperature=b: grid "temperature" is not in fog.vdb' "mx_1.vdb" \
  "$VOXWARP" morph pq.json multi.vdb fog.vdb 'mx_#.vdb' --frames 3 --missing temperature=b --missing vel=a
"$VOXWARP" morph pq.json multi.vdb fog.vdb 'keep_#.vdb' --frames 3 --missing temperature=a --missing vel=fade --quiet
info keep_3.vdb
grids() { python3 -c "import json,sys; print(' '.join('%s:%d' % (g['name'], g['active_voxels'] > 0) for g in json.load(open(sys.argv[1]))['grids']))" "$1"; }
check "kept and faded grids are there (vel faded out at t = 1)" test "$(grids keep_3.vdb.json)" = "density:1 flags:1 temperature:1 vel:0"
"$VOXWARP" morph pq.json multi.vdb fog.vdb 'skip_#.vdb' --frames 3 --missing temperature=skip --missing vel=skip --quiet
info skip_2.vdb
check "skipped grids are left out (B's grids)" test "$(grids skip_2.vdb.json)" = "density:1"
check "skip: frame 3 is B" "$VW_REF" compare skip_3.vdb fog.vdb --tol 0

# usage and scene errors: one line, exit 2, nothing written
cat > affine.json <<'EOF'
{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}
EOF
expect_error "a features-only time control refuses an affine warp" 2 "time-control per-feature needs exactly one features warp" "u_1.vdb" \
  "$VOXWARP" morph affine.json A.vdb B.vdb 'u_#.vdb' --frames 3 --time-control per-feature
expect_error "--frames is required" 2 "--frames N is required" "" "$VOXWARP" morph pq.json A.vdb B.vdb 'u_#.vdb'
expect_error "OUT needs a token" 2 "has no frame token" "" "$VOXWARP" morph pq.json A.vdb B.vdb u.vdb --frames 3
expect_error "unknown schedule" 2 'unknown schedule "cubic"' "" "$VOXWARP" morph pq.json A.vdb B.vdb 'u_#.vdb' --frames 3 --blend density=cubic
expect_error "unknown time control" 2 "--time-control: expected" "" "$VOXWARP" morph pq.json A.vdb B.vdb 'u_#.vdb' --frames 3 --time-control later
expect_error "opacity is for fog" 2 'grid "surface" is a level set' "u_1.vdb" "$VOXWARP" morph pq.json LA.vdb LB.vdb 'u_#.vdb' --frames 3 --blend opacity
expect_error "no such grid for --blend" 2 '--blend nope=...: no float or vec3 grid named "nope"' "u_1.vdb" "$VOXWARP" morph pq.json A.vdb B.vdb 'u_#.vdb' --frames 3 --blend nope=linear
expect_error "a missing input" 1 "nothere.vdb" "u_1.vdb" "$VOXWARP" morph pq.json A.vdb nothere.vdb 'u_#.vdb' --frames 3
# any warp class with an interpolate: an affine morph turns. B is A turned by 90 degrees
# about z, grown 1.5x and moved (by OpenVDB's GridTransformer); half-way, both sides land
# on A turned by 45 degrees, grown 1.25x and moved half as far (the composition method),
# which GridTransformer makes from A directly.
"$VW_REF" make smooth-fog S.vdb --radius 0.8 --voxel 0.05
affine_scene turn.json "[[0,-1.5,0,1.0],[1.5,0,0,0.5],[0,0,1.5,0]]"
affine_scene half.json "[[0.88388348,-0.88388348,0,0.5],[0.88388348,0.88388348,0,0.25],[0,0,1.25,0]]"
"$VW_REF" transform turn.json S.vdb SB.vdb
"$VW_REF" transform half.json S.vdb half_ref.vdb
"$VOXWARP" morph turn.json S.vdb SB.vdb 'af_#.vdb' --frames 3 --quiet
check "affine morph: frame 1 is A" "$VW_REF" compare af_1.vdb S.vdb --tol 0
check "affine morph: frame 3 is B" "$VW_REF" compare af_3.vdb SB.vdb --tol 0
# (B's side is A resampled twice, so its support grows by about a voxel: the activity
# differs on the boundary layer; the values agree within 0.02 and the mass within 0.5%. A
# plain blend of the matrices would shrink the ball to 0.9x instead and fail both.)
check "affine morph: half-way is A turned 45 degrees, grown 1.25x (OpenVDB)" \
  "$VW_REF" compare af_2.vdb half_ref.vdb --tol 0.02 --max-mismatch 6000
info af_2.vdb
info half_ref.vdb
check "affine morph: half-way holds the mass of A turned and grown (within 0.5%)" python3 -c "
import json, sys
m = [json.load(open(f + '.json'))['grids'][0]['mass'] for f in ('af_2.vdb', 'half_ref.vdb')]
sys.exit(0 if abs(m[0] - m[1]) <= 0.005 * m[1] else 1)"
# pairing grids whose names differ: --pair A_GRID=B_GRID
"$VW_REF" make multi mB.vdb --center 1,0.5,0
expect_error "an unpaired grid suggests --pair" 2 'grid "temperature" is in mB.vdb but not in A.vdb: choose --pair' "pr_1.vdb" \
  "$VOXWARP" morph pq.json A.vdb mB.vdb 'pr_#.vdb' --frames 3 --missing vel=skip
expect_error "--pair names a grid that is not there" 2 '--pair density=nope: no float or vec3 grid named "nope" in mB.vdb' "pr_1.vdb" \
  "$VOXWARP" morph pq.json A.vdb mB.vdb 'pr_#.vdb' --frames 3 --pair density=nope
"$VOXWARP" morph pq.json A.vdb mB.vdb 'pr_#.vdb' --frames 3 --pair density=temperature \
  --missing density=skip --missing vel=skip --quiet
info pr_3.vdb
info mB.vdb
check "--pair: the last frame's density holds B's temperature" python3 -c "
import json, sys
f = {g['name']: g for g in json.load(open('pr_3.vdb.json'))['grids']}
b = {g['name']: g for g in json.load(open('mB.vdb.json'))['grids']}
sys.exit(0 if abs(f['density']['mass'] - b['temperature']['mass']) <= 1e-3 * b['temperature']['mass'] else 1)"

# --shard, --resume, --stats
"$VOXWARP" morph pq.json A.vdb B.vdb 'sh_#.vdb' --frames 3 --shard 1/2 --quiet
check "--shard 1/2 takes frames 1 and 3" test "$(ls sh_*.vdb | tr '\n' ' ')" = "sh_1.vdb sh_3.vdb "
"$VOXWARP" morph pq.json A.vdb B.vdb 'sh_#.vdb' --frames 3 --shard 2/2 --stats 'st_#.json' --quiet
check "--shard 2/2 takes frame 2" test -s sh_2.vdb
check "--stats writes the frame's statistics" python3 -c "
import json, sys
s = json.load(open('st_2.json'))
sys.exit(0 if s['voxels_active_out'] > 0 and s['mapping_evaluations'] > 0 and s['seconds']['total'] > 0 else 1)"
check "--stats only for the frames run" test ! -e st_1.json
rm sh_2.vdb
cp -p sh_1.vdb sh_1.keep
"$VOXWARP" morph pq.json A.vdb B.vdb 'sh_#.vdb' --frames 3 --resume 2>resume.txt
check "--resume morphs only the missing frame" grep -q "1 frames written, 2 already there" resume.txt
check "--resume leaves finished frames alone" cmp -s sh_1.vdb sh_1.keep
check "--resume: the frame made again is t = 1/2 (frame 3 of 5 above)" "$VW_REF" compare sh_2.vdb m_0003.vdb --tol 0
check "preview takes --quiet" "$VOXWARP" preview sh_2.vdb sh_2.exr --quiet

# an FFD morphs too: its control points go from the rest lattice to the scene's; B (A
# warped by the FFD) has no reverse FFD, so B's side undoes it with "invert" (Newton)
# (a class without interpolate is refused by name: tests/unit/test_interpolate.c)
python3 - <<'PY'
import json
pts = []
for i in range(2):
    for j in range(2):
        for k in range(2):
            p = [-1.2 + 2.4 * i, -1.2 + 2.4 * j, -1.2 + 2.4 * k]
            if i == 1: p[0] += 0.6; p[1] += 0.3 * j
            pts.append(p)
json.dump({"voxwarp": 1, "warps": [{"type": "ffd", "basis": "bernstein", "lattice": {
    "origin": [-1.2, -1.2, -1.2], "u": [2.4, 0, 0], "v": [0, 2.4, 0], "w": [0, 0, 2.4],
    "count": [2, 2, 2]}, "points": pts}]}, open('ffd.json', 'w'))
PY
"$VOXWARP" warp ffd.json S.vdb SF.vdb --quiet
"$VOXWARP" morph ffd.json S.vdb SF.vdb 'ffd_#.vdb' --frames 3 --quiet
check "ffd morph: frame 1 is A" "$VW_REF" compare ffd_1.vdb S.vdb --tol 0
check "ffd morph: frame 3 is B" "$VW_REF" compare ffd_3.vdb SF.vdb --tol 0
info ffd_2.vdb
info SF.vdb
info S.vdb
check "ffd morph: the half-way frame's mass lies between A's and B's" python3 -c "
import json, sys
a, m, b = (json.load(open(f + '.json'))['grids'][0]['mass'] for f in ('S.vdb', 'ffd_2.vdb', 'SF.vdb'))
sys.exit(0 if min(a, b) < m < max(a, b) else 1)"
cat > twist.json <<'EOF2'
{"voxwarp": 1, "warps": [{"type": "twist", "origin": [0, 0, 0], "axis": [0, 0, 1], "rate": 0.5}]}
EOF2
# a twist interpolates its rate; its reverse is the twist by -R (B's side, one warp)
"$VOXWARP" warp twist.json S.vdb ST.vdb --quiet
"$VOXWARP" morph twist.json S.vdb ST.vdb 'tw_#.vdb' --frames 3 --quiet
check "twist morph: frame 1 is A" "$VW_REF" compare tw_1.vdb S.vdb --tol 0
check "twist morph: frame 3 is B" "$VW_REF" compare tw_3.vdb ST.vdb --tol 0
printf '{"voxwarp": 1, "warps": [{"type": "twist", "origin": [0, 0, 0], "axis": [0, 0, 1], "rate": 0.25}]}\n' > half_twist.json
"$VOXWARP" warp half_twist.json S.vdb SH.vdb --quiet
check "twist morph: half-way is the twist at half the rate" "$VW_REF" compare tw_2.vdb SH.vdb --tol 0.02 --max-mismatch 6000

check "N = 1 writes A to a plain name" "$VOXWARP" morph pq.json A.vdb B.vdb one.vdb --frames 1 --quiet
check "N = 1: the frame is A" "$VW_REF" compare one.vdb A.vdb --tol 0
finish
