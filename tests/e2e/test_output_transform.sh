# --voxel-size and --like (the output's transform is the user's choice) for warp and batch:
# a warp that moves nothing then equals OpenVDB's tools::resampleToMatch onto that
# transform; a volume scaled up 4x at a 4x voxel size keeps its voxel count and matches
# GridTransformer scaled the same way at the input's voxels resampled; level sets come out
# valid with the new voxel size's background; bad values are one line, exit 2.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make smooth-fog fog.vdb --radius 1 --voxel 0.05
"$VW_REF" make levelset-sphere ls.vdb --radius 1 --voxel 0.05
affine_scene id.json "[[1,0,0,0],[0,1,0,0],[0,0,1,0]]"
affine_scene up4.json "[[4,0,0,0.0113],[0,4,0,-0.0071],[0,0,4,0.0037]]"
"$VW_REF" make fog-sphere ref.vdb --radius 2 --voxel 0.0731
info() { "$VW_REF" info "$1" > "$1.json"; }
field() { python3 -c "import json,sys; print(json.load(open(sys.argv[1] + '.json'))['grids'][0][sys.argv[2]])" "$1" "$2"; }

# a plain resampling equals OpenVDB's (values to float precision; the activity differs on
# about 3% of the voxels, where output centres land on input voxels exactly — 0.08 is 1.6
# input voxels — and OpenVDB's BoxSampler adds a layer that the contract's rule does not:
# 288 voxels only in OpenVDB's output, none only in voxwarp's, with the zero-weight rule)
"$VOXWARP" warp id.json fog.vdb fog_08.vdb --voxel-size 0.08 --quiet
"$VW_REF" resample-to fog.vdb fog_08_ref.vdb --voxel-size 0.08
check "--voxel-size: = resampleToMatch (OpenVDB)" "$VW_REF" compare fog_08.vdb fog_08_ref.vdb --tol 1e-6 --max-mismatch 400
"$VOXWARP" warp id.json fog.vdb fog_like.vdb --like ref.vdb --quiet
"$VW_REF" resample-to fog.vdb fog_like_ref.vdb --like ref.vdb
check "--like: = resampleToMatch onto REF (OpenVDB)" "$VW_REF" compare fog_like.vdb fog_like_ref.vdb --tol 1e-6 --max-mismatch 400
info fog_like.vdb
check "--like: the output's voxel size is REF's" python3 -c "import sys; sys.exit(0 if abs($(field fog_like.vdb voxel_size | tr -d '[]' | cut -d, -f1) - 0.0731) < 1e-12 else 1)"

# scaled up 4x at a 4x voxel: about the same voxels (fractional offsets add at most a
# boundary layer) and the same index-space mass
"$VOXWARP" warp up4.json fog.vdb up4.vdb --voxel-size 0.2 --quiet
info fog.vdb
info up4.vdb
echo "voxels: input $(field fog.vdb active_voxels), scaled 4x at voxel 0.2: $(field up4.vdb active_voxels)"
check "scaled 4x at a 4x voxel: about as many voxels (within 15%)" python3 -c "
import sys; a, b = $(field fog.vdb active_voxels), $(field up4.vdb active_voxels); sys.exit(0 if abs(a - b) <= 0.15 * a else 1)"
check "scaled 4x at a 4x voxel: the same mass in index space (within 1%)" python3 -c "
import sys; a, b = $(field fog.vdb mass), $(field up4.vdb mass); sys.exit(0 if abs(a - b) <= 0.01 * a else 1)"

# level sets: valid, with the background of the new voxel size (half width 3 voxels)
"$VOXWARP" warp id.json ls.vdb ls_08.vdb --voxel-size 0.08 --quiet
info ls_08.vdb
check "level set at a new voxel size is a valid level set" python3 -c "import json,sys; sys.exit(0 if json.load(open('ls_08.vdb.json'))['grids'][0]['valid_levelset'] else 1)"
check "its background is 3 voxels of 0.08" python3 -c "import json,sys; g = json.load(open('ls_08.vdb.json'))['grids'][0]; sys.exit(0 if abs(float(g['background']) - 0.24) < 1e-6 else 1)"

# batch takes them too
"$VOXWARP" batch id.json fog.vdb 'b_#.vdb' --frames 1-2 --voxel-size 0.08 --quiet
check "batch --voxel-size: frame 2 = the warp's" "$VW_REF" compare b_2.vdb fog_08.vdb --tol 0

# bad values
expect_error "--voxel-size 0" 2 "--voxel-size: expected a length > 0" "bad.vdb" "$VOXWARP" warp id.json fog.vdb bad.vdb --voxel-size 0
expect_error "--voxel-size with --like" 2 "give one" "bad.vdb" "$VOXWARP" warp id.json fog.vdb bad.vdb --voxel-size 0.1 --like ref.vdb
expect_error "--like a missing file" 1 "nothere.vdb" "bad.vdb" "$VOXWARP" warp id.json fog.vdb bad.vdb --like nothere.vdb
expect_error "a resolution beyond the memory limit suggests --voxel-size" 1 "larger --voxel-size" "bad.vdb" \
  "$VOXWARP" warp id.json fog.vdb bad.vdb --voxel-size 0.001 --max-memory 64M
finish
