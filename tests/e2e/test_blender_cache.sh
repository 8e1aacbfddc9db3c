# Caches shaped like Blender's Mantaflow gas caches (tests/reference/ref_mantaflow.cpp,
# checked against a real Blender 3.4 bake in docs/blender.md): every item of issue 13 that
# a file can show. Res 32: the cache has 12 grids over a 32^3 domain at index 0..31.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make-mantaflow cache.vdb --res 32
info() { "$VW_REF" info "$1" > "$1.json"; }
# grid FILE GRID FIELD: a field of one grid of `vw_ref info`
grid() { python3 -c "
import json,sys; d=json.load(open(sys.argv[1]+'.json'))
g=[g for g in d['grids'] if g['name']==sys.argv[2]][0]; print(g.get(sys.argv[3]))" "$1" "$2" "$3"; }
info cache.vdb
voxel=0.125

# 1. zero-weight stencil voxels: a one-voxel shift adds no layer (linear and quadratic)
affine_scene shift.json "[[1,0,0,$voxel],[0,1,0,0],[0,0,1,0]]"
for s in linear quadratic; do
  "$VOXWARP" warp shift.json cache.vdb shift_$s.vdb --sampler $s --quiet
  info shift_$s.vdb
  check "$s: a one-voxel shift keeps density's $(grid cache.vdb density active_voxels) voxels" \
    test "$(grid shift_$s.vdb density active_voxels)" = "$(grid cache.vdb density active_voxels)"
done
check "the shifted density's bbox starts one voxel up in x, not below" \
  test "$(grid shift_linear.vdb density index_bbox)" = "$(python3 -c "
import json; g=[g for g in json.load(open('cache.vdb.json'))['grids'] if g['name']=='density'][0]
lo,hi=g['index_bbox']; print([[lo[0]+1,lo[1],lo[2]],[hi[0]+1,hi[1],hi[2]]])")"
#    --clip-to-input: a cache with a fixed domain stays in it (Blender refuses index < 0)
affine_scene down.json "[[1,0,0,-0.6],[0,1,0,0],[0,0,1,-0.4]]"
"$VOXWARP" warp down.json cache.vdb down.vdb --quiet
"$VOXWARP" warp down.json cache.vdb clipped.vdb --clip-to-input --quiet
info down.vdb; info clipped.vdb
check "without the clip the moved velocity reaches below index 0" python3 -c "
import sys; sys.exit(0 if $(grid down.vdb velocity index_bbox)[0][0] < 0 else 1)"
for g in density velocity temperature; do
  check "--clip-to-input: $g stays in the domain 0..31" python3 -c "
import sys; b=$(grid clipped.vdb $g index_bbox); sys.exit(0 if min(b[0]) >= 0 and max(b[1]) <= 31 else 1)"
done

# 2 + 3. velocity: class staggered, no vector_type. A quarter turn about z must turn it
# (contravariant by its name) and read its faces: the exact answer is a permutation of the
# stored face values (ref_mantaflow --expect rotz90)
affine_scene rotz.json "[[0,-1,0,0],[1,0,0,0],[0,0,1,0]]"
"$VW_REF" make-mantaflow expect.vdb --res 32 --expect rotz90
"$VOXWARP" warp rotz.json cache.vdb rot.vdb --grid velocity 2>rot_notes.txt
cat rot_notes.txt
check "a note says velocity is turned as a velocity, and why" \
  grep -q 'vec3 grid "velocity" turned by the warp as contravariant-relative (no vector_type metadata; named as Houdini and Blender name velocities)' rot_notes.txt
"$VW_REF" compare rot.vdb expect.vdb --grid velocity --tol 2e-3 --max-mismatch 100000 > cmp.txt || true
cat cmp.txt
check "every expected face voxel is there" grep -q 'only_b=0 ' cmp.txt
check "the turned staggered velocity equals the exact one" grep -q ' ok' cmp.txt
"$VOXWARP" warp rotz.json cache.vdb rot_inv.vdb --grid velocity --vector-type velocity=invariant 2>inv_notes.txt
check "--vector-type velocity=invariant: a note says it is not turned" \
  grep -q 'vec3 grid "velocity" resampled, not turned by the warp: invariant (declared by --vector-type)' inv_notes.txt
check "--vector-type velocity=invariant: not turned, so not the exact answer" \
  bash -c "! '$VW_REF' compare rot_inv.vdb expect.vdb --grid velocity --tol 2e-3 --max-mismatch 100000 >/dev/null"
expect_error "--vector-type needs a known type" 2 'vector-type: expected GRID=TYPE' rot_bad.vdb \
  "$VOXWARP" warp rotz.json cache.vdb rot_bad.vdb --vector-type velocity=sideways

# 4 + 5 + 6. the whole resumable cache through a bend: level sets with background 0 stay
# plain grids (a note each, no failure), +inf stays +inf, fog stays >= 0 with quadratic
cat > bend.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "segment", "source": {"from": [2, 2, 0.4], "to": [2, 2, 1.6]}, "target": {"from": [2, 2, 0.4], "to": [2, 2, 1.6]}},
  {"kind": "segment", "source": {"from": [2, 2, 1.6], "to": [2, 2, 2.8]}, "target": {"from": [2, 2, 1.6], "to": [2.7, 2, 2.5]}}]}]}
JSON
rc=0
"$VOXWARP" warp bend.json cache.vdb bent.vdb --sampler quadratic 2>bend_notes.txt || rc=$?
cat bend_notes.txt
check "the whole cache warps (exit 0)" test "$rc" -eq 0
for g in phi_inflow phi_obstacle phi_out; do
  check "a note names cache.vdb and $g, kept as a plain grid" \
    grep -q "cache.vdb: grid \"$g\" is a level set with background 0, not a positive distance; warped as a plain grid" bend_notes.txt
done
info bent.vdb
check "every grid is written" test "$(python3 -c "import json; print(len(json.load(open('bent.vdb.json'))['grids']))")" = 12
check "phi_obstacle: no NaN" test "$(grid bent.vdb phi_obstacle nan_count)" = 0
check "phi_obstacle: its +inf voxels stay infinite" python3 -c "import sys; sys.exit(0 if $(grid bent.vdb phi_obstacle inf_count) > 0 else 1)"
for g in density temperature flame; do
  check "quadratic: $g stays >= 0 and <= its input's max" python3 -c "
import sys; sys.exit(0 if $(grid bent.vdb $g min_value) >= 0 and $(grid bent.vdb $g max_value) <= $(grid cache.vdb $g max_value) else 1)"
done
check "the level sets keep their class" test "$(grid bent.vdb phi_inflow class)" = "level set"
check "half floats kept" bash -c "vdb_print -l -m bent.vdb | grep -q 'is_saved_as_half_float: true'"
"$VW_REF" make-mantaflow zip.vdb --res 16 --compression zip
check "a zip-compressed cache warps too" "$VOXWARP" warp bend.json zip.vdb zip_out.vdb --quiet
#    --exclude-grid and --grid patterns
"$VOXWARP" warp bend.json cache.vdb excl.vdb --exclude-grid 'phi_*' --exclude-grid flags --quiet
for g in phi_inflow phi_out; do
  check "--exclude-grid 'phi_*': $g copied through unchanged" "$VW_REF" compare excl.vdb cache.vdb --grid $g --tol 0
done
info excl.vdb  # (compare takes inf - inf for a difference: phi_obstacle by its numbers)
for f in active_voxels inf_count min_value max_value mass index_bbox; do
  check "--exclude-grid 'phi_*': phi_obstacle's $f unchanged" test "$(grid excl.vdb phi_obstacle $f)" = "$(grid cache.vdb phi_obstacle $f)"
done
check "--exclude-grid 'phi_*': density still warped" bash -c "! '$VW_REF' compare excl.vdb cache.vdb --grid density --tol 0 >/dev/null"
"$VOXWARP" warp bend.json cache.vdb only_phi.vdb --grid 'phi_*' --quiet
check "--grid 'phi_*': density untouched" "$VW_REF" compare only_phi.vdb cache.vdb --grid density --tol 0
check "--grid 'phi_*': phi_inflow warped" bash -c "! '$VW_REF' compare only_phi.vdb cache.vdb --grid phi_inflow --tol 0 >/dev/null"

# 10. a missing grid: the message lists what the file has
expect_error "--grid heat: lists the grids" 2 'cache.vdb: no grid named "heat"; the file has "density", "flame", "fuel"' heat.vdb \
  "$VOXWARP" warp bend.json cache.vdb heat.vdb --grid heat
expect_error "--grid 'smoke*': no match, listed" 2 'no grid matches "smoke\*"; the file has "density"' smoke.vdb \
  "$VOXWARP" warp bend.json cache.vdb smoke.vdb --grid 'smoke*'

# 7. batch: creates the output folder; one reason for every frame is said once
for f in 1 2 3; do cp cache.vdb "fluid_data_000$f.vdb"; done
"$VOXWARP" batch bend.json 'fluid_data_####.vdb' 'warped/cache/fluid_data_####.vdb' --frames 1-3 --quiet
check "batch made warped/cache/ and wrote 3 frames" test "$(ls warped/cache | wc -l)" -eq 3
rc=0
"$VOXWARP" batch bend.json 'fluid_data_####.vdb' 'w2/fluid_data_####.vdb' --frames 1-3 --grid heat --quiet 2>batch_err.txt || rc=$?
cat batch_err.txt
check "batch: exit 1" test "$rc" -eq 1
check "batch: the same reason for 3 frames is one line" test "$(grep -c . batch_err.txt)" -eq 1
check "batch: ... naming the frames and the reason" \
  grep -q '^voxwarp: 3 of 3 frames failed: 3 frames from 1 to 3 (fluid_data_####.vdb: no grid named "heat"' batch_err.txt

# morph: the cache with itself through the bend (no level-set failure); and against a file
# that lacks 10 of its warpable grids, every one named
cat > morph.json <<'JSON'
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "point", "source": {"origin": [2, 2, 1]}, "target": {"origin": [2.3, 2, 1.2]}}]}]}
JSON
rc=0
"$VOXWARP" morph morph.json cache.vdb cache.vdb 'm_####.vdb' --frames 3 2>morph_err.txt || rc=$?
cat morph_err.txt
check "morph of the resumable cache succeeds" test "$rc" -eq 0
check "morph: the phi_inflow note is said once, not per frame and side" test "$(grep -c phi_inflow morph_err.txt)" -eq 1
"$VW_REF" make fog-sphere sphere.vdb --voxel $voxel --radius 2.1 --center 2,2,2
expect_error "morph: every missing grid is named" 2 '10 grids are in only one input (cache.vdb): "flame", "fuel", "react"' m.vdb \
  "$VOXWARP" morph morph.json cache.vdb sphere.vdb 'mm_####.vdb' --frames 2

# progress on a terminal (script(1) gives the commands one): frames done and time left
if command -v script >/dev/null; then
  script -qc "'$VOXWARP' batch bend.json 'fluid_data_####.vdb' 'w3/f_####.vdb' --frames 1-3" /dev/null > tty_batch.txt 2>&1 || true
  check "batch on a terminal: frames done, rate, time left" grep -aq 'batch: 2/3 frames, [0-9.]* frames/s, [0-9]*s left; frame 3' tty_batch.txt
  script -qc "'$VOXWARP' morph morph.json cache.vdb cache.vdb 'tm_####.vdb' --frames 3" /dev/null > tty_morph.txt 2>&1 || true
  check "morph on a terminal: frame k/N and time left" grep -aq 'frame 3/3, [0-9]*s left' tty_morph.txt
else
  echo "skip: no script(1) for the terminal progress checks"
fi

# 8. preview: at least 512 pixels, --size, --up z (Blender is Z-up: seen from the side)
png_size() { python3 -c "
import struct,sys; d=open(sys.argv[1],'rb').read(24); print(*struct.unpack('>II', d[16:24]))" "$1"; }
"$VOXWARP" preview cache.vdb top.png --grid density
"$VOXWARP" preview cache.vdb side.png --grid density --up z
"$VOXWARP" preview cache.vdb big.png --grid density --size 700
echo "top $(png_size top.png), side $(png_size side.png), big $(png_size big.png)"
check "preview: at least 512 pixels" python3 -c "import sys; w,h=map(int,'$(png_size top.png)'.split()); sys.exit(0 if max(w,h) >= 512 else 1)"
check "preview --size 700: 700 pixels" python3 -c "import sys; w,h=map(int,'$(png_size big.png)'.split()); sys.exit(0 if max(w,h) == 700 else 1)"
check "preview --up z: the plume (taller in z) is taller than wide" python3 -c "import sys; w,h=map(int,'$(png_size side.png)'.split()); sys.exit(0 if h > w else 1)"
check "preview --up z from the top: the plume is not taller than wide" python3 -c "import sys; w,h=map(int,'$(png_size top.png)'.split()); sys.exit(0 if h <= w else 1)"
# the demo: a 1024 px before/after with the features drawn (coloured lines over grey fog)
"$VOXWARP" demo demo --quiet > /dev/null
check "demo picture: 1024 pixels wide" test "$(png_size demo/demo.png | cut -d' ' -f1)" = 1024
coloured() { python3 - "$1" <<'PY'
import struct, sys, zlib
d = open(sys.argv[1], 'rb').read(); i = 8; idat = b''
while i < len(d):
    n, = struct.unpack('>I', d[i:i+4]); t = d[i+4:i+8]
    if t == b'IHDR': w, h = struct.unpack('>II', d[i+8:i+16]); ct = d[i+17]
    if t == b'IDAT': idat += d[i+8:i+8+n]
    i += 12 + n
raw = zlib.decompress(idat); bpp = 4 if ct == 6 else 3; stride = w * bpp
assert all(raw[y * (stride + 1)] == 0 for y in range(h)), "filter 0 rows only"
n = sum(1 for y in range(h) for x in range(w)
        if raw[y*(stride+1)+1+x*bpp] - raw[y*(stride+1)+1+x*bpp+2] > 100)
print(n)
PY
}
check "demo picture: the features are drawn (orange-ish pixels on grey fog)" python3 -c "import sys; sys.exit(0 if $(coloured demo/demo.png) > 200 else 1)"
expect_error "--up z --axis z is refused" 2 'must differ from --axis' bad.png \
  "$VOXWARP" preview cache.vdb bad.png --up z --axis z
finish
