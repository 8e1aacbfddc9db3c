# Level-set morph by interpolating distance fields (Cohen-Or et al. 1998): frame t is
# (1-t) phi_A + t phi_B of the two warped level sets, renormalised. Two concentric balls of
# radius 0.5 and 1 (10 and 20 voxels: their surfaces 10 voxels apart, more than the bands'
# 3) under an identity scene: the blend of the two exact distance fields is exactly the
# distance to the ball of radius (1-t) 0.5 + t, so every in-between frame must be that ball
# (within 0.2 voxel of its distance near the surface, beyond the inputs' own error) -- which
# holds only if the bands were widened to reach across the gap -- and every frame a valid
# narrow-band level set of the input's half width (tools::checkLevelSet).
source "$(dirname "$0")/lib.sh"
"$VW_REF" make levelset-sphere small.vdb --radius 0.5 --voxel 0.05 --center 0.01,-0.02,0.015
"$VW_REF" make levelset-sphere big.vdb --radius 1 --voxel 0.05 --center 0.01,-0.02,0.015
printf '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}]}\n' > id.json
"$VOXWARP" morph id.json small.vdb big.vdb 'ls_#.vdb' --frames 5 --quiet
sphere_error() { "$VW_REF" sphere-error "$1" --center 0.01,-0.02,0.015 --radius "$2" | sed -n 's/.*max_error \([0-9.]*\).*/\1/p'; }
base=$(python3 -c "print(max($(sphere_error small.vdb 0.5), $(sphere_error big.vdb 1)))")
for k in 1 2 3 4 5; do
  r=$(python3 -c "print(0.5 + 0.5 * ($k - 1) / 4)")
  check "frame $k: a valid level set of half width 3 ($("$VW_REF" levelset-quality ls_$k.vdb || true))" \
    sh -c "'$VW_REF' levelset-quality ls_$k.vdb | grep -q 'check \"\" .*half_width 3.000'"
  e=$(sphere_error ls_$k.vdb "$r")
  check "frame $k: the ball of radius $r (max error $e voxels near the surface, inputs' own $base)" \
    python3 -c "import sys; sys.exit(0 if $e <= $base + 0.2 else 1)"
done
finish
