# Several grids in one file; metadata, classes, copied-through grids; vectors follow the
# warp; level sets stay level sets; fog mass is conserved on request; an identity warp
# returns its input unchanged.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make multi multi.vdb
affine_scene rot.json "[[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]"
"$VOXWARP" warp rot.json multi.vdb out.vdb 2>notes.txt
"$VW_REF" info multi.vdb > in_info.json
"$VW_REF" info out.vdb > out_info.json
check "a note says the int grid is copied through" grep -q 'grid "flags".*copied through unchanged' notes.txt
names() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(' '.join(g['name']+':'+g['type']+':'+g['class'] for g in d['grids']))" "$1"; }
check "same grids, types and classes in the same order" test "$(names in_info.json)" = "$(names out_info.json)"
# OpenVDB's own file_* statistics (bbox, voxel count, memory) change with the warp
meta() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d.get('file_metadata'), [sorted((k,v) for k,v in g['metadata'].items() if not k.startswith('file_')) for g in d['grids']])" "$1"; }
check "metadata kept" test "$(meta in_info.json)" = "$(meta out_info.json)"
flags() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); g=[g for g in d['grids'] if g['name']=='flags'][0]; print(g['active_voxels'], g['index_bbox'], g['leaf_count'])" "$1"; }
check "int grid copied unchanged" test "$(flags in_info.json)" = "$(flags out_info.json)"
for g in density temperature vel; do
  "$VW_REF" transform rot.json multi.vdb ref_$g.vdb --grid $g
done
"$VOXWARP" warp rot.json multi.vdb sampled.vdb --vectors sample --quiet
check "density = GridTransformer" "$VW_REF" compare out.vdb ref_density.vdb --grid density --tol 1e-5
check "temperature = GridTransformer" "$VW_REF" compare out.vdb ref_temperature.vdb --grid temperature --tol 1e-5
check "--vectors sample: vel = GridTransformer (plain sampling)" "$VW_REF" compare sampled.vdb ref_vel.vdb --grid vel --tol 1e-5
# grids left out by --grid are written as they were read (voxwarp keeps only the NanoVDB
# copy of a warpable grid after reading, and rebuilds the tree from it to copy it through)
"$VOXWARP" warp rot.json multi.vdb only_density.vdb --grid density --quiet
for g in temperature vel; do
  check "--grid density: $g copied through bit for bit" "$VW_REF" compare multi.vdb only_density.vdb --grid $g --tol 0
done
# A uniform velocity (1, 0, 0) turned 30° about z must point along (cos 30°, sin 30°, 0)
# everywhere when vectors follow the warp (v' = J_fwd v), and stay along x when only
# sampled: every output vector is a multiple of the turned (or unturned) input vector,
# so the direction of their sum says it exactly.
"$VW_REF" make uniform-vel flow.vdb
"$VOXWARP" warp rot.json flow.vdb flow_t.vdb --quiet
"$VOXWARP" warp rot.json flow.vdb flow_s.vdb --vectors sample --quiet
direction() { "$VW_REF" info "$1" | python3 -c "
import json,sys,math; s=json.load(sys.stdin)['grids'][0]['vector_sum']; n=math.sqrt(sum(c*c for c in s)); print(' '.join('%.5f' % (c/n) for c in s))"; }
echo "turned: $(direction flow_t.vdb), sampled: $(direction flow_s.vdb)"
check "contravariant vectors turn with the volume" test "$(direction flow_t.vdb)" = "0.86603 0.50000 0.00000"
check "--vectors sample leaves them along x" test "$(direction flow_s.vdb)" = "1.00000 0.00000 0.00000"
# level sets: a valid narrow band of the same half width after a (non-rigid) warp
"$VW_REF" make levelset-sphere ls.vdb
affine_scene stretch.json "[[1.1,0,0,0.0123],[0,0.95,0,-0.031],[0,0.05,1,0.047]]"
"$VOXWARP" warp stretch.json ls.vdb ls_out.vdb --quiet
field() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['grids'][0].get(sys.argv[2]))" "$1" "$2"; }
"$VW_REF" info ls_out.vdb > ls_info.json
"$VW_REF" info ls.vdb > ls_in_info.json
check "level set output is a valid level set" test "$(field ls_info.json valid_levelset)" = "True"
check "same half width" test "$(field ls_info.json half_width)" = "$(field ls_in_info.json half_width)"
# a rigid warp is not rebuilt: the band is resampled and its inside flood-filled, as
# OpenVDB's GridTransformer does -- the two must agree, and the centre must be inside
affine_scene move.json "[[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]"
"$VOXWARP" warp move.json ls.vdb ls_rigid.vdb --quiet
"$VW_REF" transform move.json ls.vdb ls_rigid_ref.vdb
check "rigid level-set warp = GridTransformer" "$VW_REF" compare ls_rigid.vdb ls_rigid_ref.vdb --tol 1e-5
"$VW_REF" info ls_rigid.vdb > ls_rigid_info.json
check "rigid level-set warp: a valid level set" test "$(field ls_rigid_info.json valid_levelset)" = "True"
check "rigid level-set warp: the centre is inside" python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 0 else 1)" "$(field ls_rigid_info.json value_at_centre)"
# a uniform growth keeps distances up to the factor: values scaled and trimmed to the band,
# no rebuild; a shrink is rebuilt. Both against the exact distance to the moved sphere
# (vw_ref make levelset-sphere: radius 1, centre 0).
"$VW_REF" make levelset-sphere unit.vdb --radius 1 --voxel 0.05
sphere_error() { "$VW_REF" sphere-error "$1" --center "$2" --radius "$3" | sed -n 's/.*max_error \([0-9.]*\).*/\1/p'; }
below() { python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < float(sys.argv[2]) else 1)" "$1" "$2"; }
base_error=$(sphere_error unit.vdb 0,0,0 1)
for s in 1.3 0.8; do
  affine_scene grow_$s.json "[[$s,0,0,0.0123],[0,$s,0,-0.031],[0,0,$s,0.047]]"
  "$VOXWARP" warp grow_$s.json unit.vdb unit_$s.vdb --quiet
  e=$(sphere_error unit_$s.vdb 0.0123,-0.031,0.047 $s)
  "$VW_REF" info unit_$s.vdb > unit_$s.json
  check "level set scaled by $s: distances near the surface within 0.05 (growth) / 0.12 (shrink, rebuilt) voxel of the exact sphere's, beyond the input's own ($e vs $base_error)" below "$e" "$(python3 -c "print($base_error + 0.05 if $s > 1 else $base_error + 0.12)")"
  check "level set scaled by $s: a valid level set of the same half width" \
    test "$(field unit_$s.json valid_levelset) $(python3 -c "print(round($(field unit_$s.json half_width), 4))")" = "True 3.0"
done
check "rebuilt level-set warp: the centre is inside" python3 -c "import sys; sys.exit(0 if float(sys.argv[1]) < 0 else 1)" "$(field ls_info.json value_at_centre)"
# mass: scaling by 1.25^3 multiplies total density by about 1.95 unless --conserve-mass
affine_scene grow.json "[[1.25,0,0,0.013],[0,1.25,0,-0.007],[0,0,1.25,0.003]]"
"$VW_REF" make smooth-fog fog.vdb
"$VOXWARP" warp grow.json fog.vdb grown.vdb --quiet
"$VOXWARP" warp grow.json fog.vdb kept.vdb --conserve-mass --quiet
mass() { "$VW_REF" info "$1" | python3 -c "import json,sys; print(json.load(sys.stdin)['grids'][0]['mass'])"; }
m0=$(mass fog.vdb); m1=$(mass grown.vdb); m2=$(mass kept.vdb)
echo "mass: input $m0, grown $m1, grown with --conserve-mass $m2"
check "without --conserve-mass mass grows ~1.95x" python3 -c "import sys; r=$m1/$m0; sys.exit(0 if abs(r-1.953125)<0.05 else 1)"
check "--conserve-mass keeps mass within 1%" python3 -c "import sys; r=$m2/$m0; sys.exit(0 if abs(r-1)<0.01 else 1)"
# identity: input unchanged, topology included
affine_scene id.json "[[1,0,0,0],[0,1,0,0],[0,0,1,0]]"
"$VOXWARP" warp id.json multi.vdb same.vdb --quiet
for g in density temperature vel; do
  check "identity keeps $g unchanged" "$VW_REF" compare same.vdb multi.vdb --grid $g --tol 0
done
finish
