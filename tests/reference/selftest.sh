#!/bin/sh
# Self-test of vw_ref (ctest: reference.selftest). usage: selftest.sh PATH/TO/vw_ref
# Checks vw_ref against OpenVDB's own tools and against closed forms (see README.md).
set -u
R=$1
S=$(cd "$(dirname "$0")" && pwd)
SC=$S/scenes
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
cd "$T" || exit 1
fails=0
ok()   { if "$@" > out.txt 2>&1; then :; else echo "FAIL: $*"; cat out.txt; fails=$((fails + 1)); fi; }
bad()  { want=$1; shift; "$@" > out.txt 2>&1; got=$?
         if [ "$got" != "$want" ]; then echo "FAIL (exit $got, want $want): $*"; cat out.txt; fails=$((fails + 1)); fi; }
has()  { if grep -q -- "$1" out.txt; then :; else echo "FAIL: no '$1' in output of the last command"; cat out.txt; fails=$((fails + 1)); fi; }

# make: every kind; the fog sphere's interior is active tiles.
for k in fog-sphere levelset-sphere vec3 multi smooth-fog; do ok "$R" make $k $k.vdb; done
ok "$R" info fog-sphere.vdb; has '"active_tiles": 4'; has '"valid_fog": true'
ok "$R" info levelset-sphere.vdb; has '"valid_levelset": true'
ok "$R" info multi.vdb; has '"vw_frame"'; has '"name": "flags"'; has '"vw_vec"'

# voxelize: no tiles left, same voxels.
ok "$R" voxelize multi.vdb vox.vdb
ok "$R" info vox.vdb; has '"active_tiles": 0'
ok "$R" compare vox.vdb multi.vdb

# Whole-voxel translation (0.5,-0.3,0.2) = (5,-3,2) voxels equals the sphere made at the
# shifted centre: at integer positions only the stencil's floor(x) corner weighs, so no
# voxel is added (contract). OpenVDB's own resamplers count all 8 corners and add the lower
# layer (background-valued): the same values, more voxels.
ok "$R" make fog-sphere shifted.vdb --center 0.5,-0.3,0.2
ok "$R" resample "$SC/translate.json" fog-sphere.vdb r.vdb
ok "$R" compare r.vdb shifted.vdb --tol 0
ok "$R" transform "$SC/translate.json" fog-sphere.vdb t.vdb
bad 1 "$R" compare t.vdb shifted.vdb --tol 0
ok "$R" compare t.vdb shifted.vdb --tol 0 --max-mismatch 100000
ok "$R" resample "$SC/translate.json" fog-sphere.vdb rr.vdb --method resampler
ok "$R" compare rr.vdb t.vdb --tol 0
ok "$R" resample "$SC/point_translate.json" fog-sphere.vdb p.vdb
ok "$R" compare p.vdb r.vdb --tol 0
ok "$R" resample "$SC/translate.json" fog-sphere.vdb rp.vdb --sampler point
ok "$R" compare rp.vdb shifted.vdb --tol 0

# Identity scenes return the input unchanged, --literal too (see above).
ok "$R" resample "$SC/identity_features.json" smooth-fog.vdb id.vdb
ok "$R" compare id.vdb smooth-fog.vdb --tol 0
# evaluated literally, an identity lands every voxel centre on an integer, where only the
# stencil's floor(x) corner weighs (contract): no layer of voxels is added
ok "$R" resample "$SC/identity_features.json" fog-sphere.vdb idl.vdb --literal
ok "$R" compare idl.vdb fog-sphere.vdb --tol 0

# Affine stacks: GridTransformer (composite matrix) == resample (inverse map) for all
# samplers; the 2-warp stack == its composite computed outside vw_ref.
for s in linear point quadratic; do
  ok "$R" transform "$SC/affine_stack.json" smooth-fog.vdb ta.vdb --sampler $s
  ok "$R" resample "$SC/affine_stack.json" smooth-fog.vdb ra.vdb --sampler $s --no-clamp
  ok "$R" compare ta.vdb ra.vdb --tol 2e-7
  ok "$R" resample "$SC/affine_stack_composite.json" smooth-fog.vdb rc.vdb --sampler $s --no-clamp
  ok "$R" compare rc.vdb ra.vdb --tol 2e-7
done

# Single features that are affine maps == the equivalent affine warp, both by the
# contract's activity rule (rounding at exact integer positions may flip a few zero-valued
# boundary voxels: small mismatch allowed); GridTransformer gives the same values, with the
# layers OpenVDB's BoxSampler adds where the rotation lands on integer positions.
ok "$R" resample "$SC/segment_rotate.json" smooth-fog.vdb f.vdb
ok "$R" resample "$SC/segment_rotate_affine.json" smooth-fog.vdb a.vdb
ok "$R" compare f.vdb a.vdb --tol 0
ok "$R" transform "$SC/segment_rotate_affine.json" smooth-fog.vdb t.vdb
ok "$R" compare f.vdb t.vdb --tol 0 --max-mismatch 100000; has 'only_a=0 '
for g in box rectangle; do
  ok "$R" resample "$SC/$g.json" smooth-fog.vdb f.vdb
  ok "$R" resample "$SC/${g}_affine.json" smooth-fog.vdb a.vdb
  ok "$R" compare f.vdb a.vdb --tol 1e-6 --max-mismatch 100
done

# Completeness of the output region for non-linear scenes: automatic box == a huge box ==
# GridResampler on a padded topology.
for s in bulge mixed_stack; do
  ok "$R" resample "$SC/$s.json" smooth-fog.vdb n.vdb
  ok "$R" resample "$SC/$s.json" smooth-fog.vdb nbig.vdb --bbox -70,-70,-70,70,70,70
  ok "$R" compare n.vdb nbig.vdb --tol 0
  ok "$R" resample "$SC/$s.json" smooth-fog.vdb nrs.vdb --method resampler
  ok "$R" compare nrs.vdb nbig.vdb --tol 0
done

# Level sets and multi-grid files.
ok "$R" resample "$SC/translate.json" levelset-sphere.vdb l.vdb
ok "$R" info l.vdb; has '"valid_levelset": true'
ok "$R" resample "$SC/affine_stack.json" levelset-sphere.vdb lr.vdb --levelset-rebuild
ok "$R" info lr.vdb; has '"valid_levelset": true'
ok "$R" resample "$SC/affine_stack.json" multi.vdb mr.vdb
ok "$R" transform "$SC/affine_stack.json" multi.vdb mt.vdb
ok "$R" compare mr.vdb mt.vdb --tol 2e-7
ok "$R" info mr.vdb; has '"vw_creator": "vw_ref"'; has '"vw_note": "int grid, copied unchanged"'
has '"units": "kelvin"'; has '"vector_type": "contravariant relative"'

# jacobian-folds.
ok "$R" jacobian-folds "$SC/identity_features.json" --box -1,-1,-1,1,1,1 --step 0.1
has 'cells=8000 folds=0 min_det=1$'
ok "$R" jacobian-folds "$SC/affine_stack.json" --box -1,-1,-1,1,1,1 --step 0.1
has 'folds=0 min_det=0.7396449'
ok "$R" jacobian-folds "$SC/swap_fold.json" --box -1,-1,-1,1,1,1 --step 0.05
if grep -q 'folds=0 ' out.txt; then echo "FAIL: swap_fold has no folds"; fails=$((fails + 1)); fi

# Errors and exit codes.
bad 2 "$R" resample "$SC/global_unsupported.json" fog-sphere.vdb x.vdb
bad 2 "$R" jacobian-folds "$SC/global_unsupported.json" --box 0,0,0,1,1,1 --step 0.5
bad 2 "$R" transform "$SC/bulge.json" fog-sphere.vdb x.vdb
bad 2 "$R" resample "$SC/translate.json" fog-sphere.vdb
bad 2 "$R" nonsense
bad 1 "$R" resample "$SC/translate.json" missing.vdb x.vdb
echo '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[0,0,0,0],[0,1,0,0],[0,0,1,0]]}]}' > sing.json
bad 1 "$R" resample sing.json fog-sphere.vdb x.vdb
has 'warps\[0\].matrix: not invertible'

# The mapping against an independent Python implementation.
if command -v python3 > /dev/null 2>&1; then
  for s in mixed_stack bulge rectangle box segment_rotate affine_stack; do
    ok python3 "$S/check_mapping.py" "$R" "$SC/$s.json" --n 40
  done
fi

if [ $fails -ne 0 ]; then echo "selftest: $fails failure(s)"; exit 1; fi
echo "selftest: ok"
