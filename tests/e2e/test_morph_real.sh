# The morph of issue 15, as a user runs it: the Stanford bunny's fog (voxel 0.11, ~10 units,
# grid "ls2fog_mesh2ls_bunny") into the Stanford dragon's (voxel 0.0023, 0.2 units, grid
# "ls2fog_mesh2ls_dragon_vrip_res"; both from tests/data/fetch-meshes) with one box feature
# from the bunny's bbox to the dragon's, 5 frames:
#   - the grids pair without being named (the only fog grid in each), with a note;
#   - every frame is written, the peak memory within a few times a plain warp's;
#   - frame 1 is A and frame 5 is B, bit for bit (default transform);
#   - the middle frame has the documented voxel size (the linear mean), sits in the
#     in-between box and holds half of each shape (its fill between A's and B's);
#   - with --voxel-size and --like: frame 1 and the last frame equal A and B resampled onto
#     that transform (and A's resampling equals OpenVDB's tools::resampleToMatch);
#   - a voxel size the memory estimate refuses is one line that suggests --voxel-size.
# Skipped (77) when the meshes could not be fetched.
source "$(dirname "$0")/lib.sh"
cache="$VW_SRC/tests/data/cache"
[ -s "$cache/bunny_fog.vdb" ] && [ -s "$cache/dragon_fog.vdb" ] || { echo "skip: no meshes"; exit 77; }
cp "$cache/bunny_fog.vdb" bunny.vdb
cp "$cache/dragon_fog.vdb" dragon.vdb
info() { "$VW_REF" info "$1" > "$1.json"; }
info bunny.vdb
info dragon.vdb
# the feature: a box from the bunny's voxel bbox to the dragon's
python3 - <<'PY'
import json
def box(name):
    g = json.load(open(name + '.json'))['grids'][0]
    dx = g['voxel_size'][0]
    lo, hi = g['index_bbox']
    o = [(l - 0.5) * dx for l in lo]
    e = [(h - l + 1) * dx for l, h in zip(lo, hi)]
    return {"origin": o, "u": [e[0], 0, 0], "v": [0, e[1], 0], "w": [0, 0, e[2]]}
scene = {"voxwarp": 1, "warps": [{"type": "features", "features": [
    {"kind": "box", "source": box('bunny.vdb'), "target": box('dragon.vdb')}]}]}
json.dump(scene, open('box.json', 'w'))
PY
# peak resident memory of a command (KiB)
peak() { python3 -c "
import resource, subprocess, sys
r = subprocess.run(sys.argv[1:], stderr=open('peak_err.txt', 'w'))
print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss if r.returncode == 0 else -1)" "$@"; }
affine_scene turn.json "[[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]"
warp_kib=$(peak "$VOXWARP" warp turn.json bunny.vdb turned.vdb --quiet)
t0=$(date +%s.%N)
morph_kib=$(peak "$VOXWARP" morph box.json bunny.vdb dragon.vdb 'bd_#.vdb' --frames 5)
t1=$(date +%s.%N)
echo "peak memory: warp of the bunny $warp_kib KiB, the 5-frame morph $morph_kib KiB ($(python3 -c "print('%.1f' % ($t1 - $t0))") s)"
check "the morph runs" test "$morph_kib" -gt 0
check "the grids pair by kind, with a note" grep -q 'note: pairing grid "ls2fog_mesh2ls_bunny".*"ls2fog_mesh2ls_dragon_vrip_res".*only fog' peak_err.txt
check "peak memory within 3x a plain warp's" test "$morph_kib" -le $((3 * warp_kib))
check "five frames" test "$(ls bd_*.vdb | wc -l)" -eq 5
check "frame 1 is A" "$VW_REF" compare bd_1.vdb bunny.vdb --tol 0
check "frame 5 is B" "$VW_REF" compare bd_5.vdb dragon.vdb --tol 0
for k in 1 2 3 4 5; do info bd_$k.vdb; done
# each frame: voxel size, voxels, world bbox, fill (mean density over its index bbox)
summary() { python3 - "$@" <<'PY'
import json, sys
for name in sys.argv[1:]:
    g = json.load(open(name + '.json'))['grids'][0]
    lo, hi = g['index_bbox']
    n = 1
    for l, h in zip(lo, hi): n *= h - l + 1
    print('%s: voxel %.5f, %d voxels, bbox %s, fill %.4f' % (name, g['voxel_size'][0],
          g['active_voxels'], [round(v * g['voxel_size'][0], 3) for v in lo + hi], g['mass'] / n))
PY
}
summary bunny.vdb bd_2.vdb bd_3.vdb bd_4.vdb dragon.vdb
python3 - <<'PY' > mid_checks.txt
import json
L = lambda n: json.load(open(n + '.json'))['grids'][0]
a, b, m = L('bunny.vdb'), L('dragon.vdb'), L('bd_3.vdb')
def world(g):
    dx = g['voxel_size'][0]; lo, hi = g['index_bbox']
    return [(l - 0.5) * dx for l in lo], [(h + 0.5) * dx for h in hi]
def fill(g):
    lo, hi = g['index_bbox']; n = 1
    for l, h in zip(lo, hi): n *= h - l + 1
    return g['mass'] / n
dx = m['voxel_size'][0]
ok_dx = abs(dx - 0.5 * (a['voxel_size'][0] + b['voxel_size'][0])) <= 1e-9 * dx
(alo, ahi), (blo, bhi), (mlo, mhi) = world(a), world(b), world(m)
gap = max(max(abs(ml - 0.5 * (x + y)) for ml, x, y in zip(mlo, alo, blo)),
          max(abs(mh - 0.5 * (x + y)) for mh, x, y in zip(mhi, ahi, bhi)))
fa, fb, fm = fill(a), fill(b), fill(m)
most = max(a['active_voxels'], b['active_voxels'])
print('voxel', int(ok_dx))
print('bbox', int(gap <= 3 * dx), '%.2f voxels' % (gap / dx))
print('fill', int(min(fa, fb) < fm < max(fa, fb) and abs(fm - 0.5 * (fa + fb)) <= 0.15 * 0.5 * (fa + fb)),
      '%.4f between %.4f and %.4f' % (fm, fa, fb))
frames = [L('bd_%d.vdb' % k)['active_voxels'] for k in range(1, 6)]
print('voxels', int(max(frames) <= 2 * most), frames)
PY
cat mid_checks.txt
mid() { grep -q "^$1 1" mid_checks.txt; }
check "middle frame: voxel size (dx_A + dx_B) / 2" mid voxel
check "middle frame: in the in-between box (within 3 voxels)" mid bbox
check "middle frame: half of each shape (fill between A's and B's, near their mean)" mid fill
check "no frame has more than twice the larger input's voxels" mid voxels

# --voxel-size: every frame at S; frame 1 and the last are A and B resampled onto it: the
# same as `voxwarp warp` with nothing moving, and for the bunny (1.4x finer) the same as
# OpenVDB's resampleToMatch of its voxelized copy (GridTransformer samples tiles in
# isolation; test_output_transform.sh checks warp --voxel-size against it on its own).
# The dragon ends 35x coarser: OpenVDB's mip-mapped decimation is no reference there.
# Activity: OpenVDB's BoxSampler counts zero-weight stencil voxels, which the contract's
# rule does not, so its result holds a layer more (2 000 and 2 294 voxels here): every
# voxel only in OpenVDB's output is allowed, at most 6 000 (about 1% of A's), none only in voxwarp's.
only_in_openvdb() { # only_in_openvdb A.vdb REF.vdb
  local out; out=$("$VW_REF" compare "$1" "$2" --tol 1e-4 --max-mismatch 6000) || return 1
  echo "$out"; echo "$out" | grep -q " only_a=0 "
}
affine_scene id.json "[[1,0,0,0],[0,1,0,0],[0,0,1,0]]"
"$VW_REF" voxelize bunny.vdb bunny_v.vdb
"$VOXWARP" morph box.json bunny.vdb dragon.vdb 'vs_#.vdb' --frames 3 --voxel-size 0.08 --quiet
"$VOXWARP" warp id.json bunny.vdb bunny_08.vdb --voxel-size 0.08 --quiet
"$VOXWARP" warp id.json dragon.vdb dragon_08.vdb --voxel-size 0.08 --quiet
"$VW_REF" resample-to bunny_v.vdb bunny_08_ref.vdb --voxel-size 0.08
for k in 1 2 3; do info vs_$k.vdb; done
check "--voxel-size: every frame at 0.08" python3 -c "
import json, sys
sys.exit(0 if all(abs(json.load(open('vs_%d.vdb.json' % k))['grids'][0]['voxel_size'][0] - 0.08) < 1e-12 for k in (1, 2, 3)) else 1)"
check "--voxel-size: frame 1 is A resampled" "$VW_REF" compare vs_1.vdb bunny_08.vdb --tol 0
check "--voxel-size: frame 3 is B resampled" "$VW_REF" compare vs_3.vdb dragon_08.vdb --tol 0
check "--voxel-size: A resampled = OpenVDB's resampleToMatch" only_in_openvdb bunny_08.vdb bunny_08_ref.vdb

# --like: REF's transform (a fog ball at voxel 0.0731)
"$VW_REF" make fog-sphere ref.vdb --voxel 0.0731 --radius 2
"$VOXWARP" morph box.json bunny.vdb dragon.vdb 'like_#.vdb' --frames 3 --like ref.vdb --quiet
"$VOXWARP" warp id.json bunny.vdb bunny_like.vdb --like ref.vdb --quiet
"$VOXWARP" warp id.json dragon.vdb dragon_like.vdb --like ref.vdb --quiet
"$VW_REF" resample-to bunny_v.vdb bunny_like_ref.vdb --like ref.vdb
check "--like: frame 1 is A resampled onto REF" "$VW_REF" compare like_1.vdb bunny_like.vdb --tol 0
check "--like: frame 3 is B resampled onto REF" "$VW_REF" compare like_3.vdb dragon_like.vdb --tol 0
check "--like: A resampled onto REF = OpenVDB's resampleToMatch" only_in_openvdb bunny_like.vdb bunny_like_ref.vdb

# a resolution the memory estimate refuses: one line, suggesting --voxel-size
expect_error "a refused resolution suggests --voxel-size" 1 "frame 1 .*more than .*--voxel-size" "tiny_1.vdb" \
  "$VOXWARP" morph box.json bunny.vdb dragon.vdb 'tiny_#.vdb' --frames 3 --voxel-size 0.0002 --max-memory 2G --quiet
finish
