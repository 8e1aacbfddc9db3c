# Level sets after warps that stretch distances unevenly (a non-rigid affine, scale
# (1.3, 0.8, 1), and a twist): the default finish (the band renormalised, --levelset-finish
# renormalize) against the full rebuild through a mesh (--levelset-finish rebuild), on a
# small sphere and, when tests/data/fetch-meshes could fetch it, the Stanford bunny's level
# set (vw_ref levelset-quality measures; OpenVDB's tools::CheckLevelSet is the oracle):
#   sphere: checkLevelSet passes; |grad phi| (central differences) within 5% of 1 on at
#     least 99% of the band's inner voxels (the band without its outermost layer); the zero
#     crossing within 0.1 voxel of the rebuild's (|phi - phi_rebuild| <= 0.1 voxel at every
#     voxel with |phi| < 1 voxel); the half width kept.
#   bunny: its ears are thinner than the band, so no SDF passes check 9 (the file itself
#     fails it) nor is Eikonal everywhere (its own band: 94%): checks 1-8, 90% Eikonal, and
#     90% of the near-surface voxels within 0.1 voxel of the rebuild's. The rebuild is the
#     worse of the two there: after a warp that moves nothing measurable (scale 1.0001) the
#     renormalised band matches the input on 99% of them, the rebuild on 94%.
# (No bend here: a bend is a forward warp, whose level-set band and thread independence
# test_forward_warps.sh checks.)
source "$(dirname "$0")/lib.sh"
"$VW_REF" make levelset-sphere sphere.vdb --radius 1 --voxel 0.05 --center 0.013,-0.021,0.007
cat > affine.json <<'EOF2'
{"voxwarp": 1, "warps": [{"type": "affine", "space": "bbox",
  "matrix": [[1.3, 0, 0, -0.15], [0, 0.8, 0, 0.1], [0, 0, 1, 0]]}]}
EOF2
cat > twist.json <<'EOF2'
{"voxwarp": 1, "warps": [{"type": "twist", "space": "bbox", "origin": [0.5, 0.5, 0.5],
  "axis": [0.2, 0.1, 1], "rate": 1.5}]}
EOF2
printf '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1.0001,0,0,0],[0,1,0,0],[0,0,1,0]]}]}\n' > near.json
half_width() { "$VW_REF" info "$1" | python3 -c "import json,sys; g=json.load(sys.stdin)['grids'][0]; print(round(g['half_width'], 4))"; }
run_case() { # run_case INPUT SCENE [levelset-quality bounds]
  local in="$1" scene="$2" base="${1%.vdb}_${2%.json}"; shift 2
  "$VOXWARP" warp "$scene" "$in" "${base}_renorm.vdb" --quiet
  "$VOXWARP" warp "$scene" "$in" "${base}_rebuild.vdb" --quiet --levelset-finish rebuild
  echo "$base rebuild:     $("$VW_REF" levelset-quality "${base}_rebuild.vdb" "$@" || true)"
  check "$base: renormalised: $("$VW_REF" levelset-quality "${base}_renorm.vdb" --against "${base}_rebuild.vdb" "$@" || true)" \
    "$VW_REF" levelset-quality "${base}_renorm.vdb" --against "${base}_rebuild.vdb" "$@"
  check "$base: half width kept" test "$(half_width "${base}_renorm.vdb")" = "$(half_width "$in")"
}
for s in affine twist; do run_case sphere.vdb $s.json --min-eikonal 0.99 --max-zero-diff 0.1; done
cache="$VW_SRC/tests/data/cache"
if [ -s "$cache/bunny_ls.vdb" ]; then
  cp "$cache/bunny_ls.vdb" bunny.vdb
  # vdb_tool wrote its background as 2.99999993 voxels: OpenVDB's background check asks 3
  bunny=(--half-width 2.9999 --checks 8 --min-eikonal 0.9)
  for s in affine twist; do run_case bunny.vdb $s.json "${bunny[@]}" --min-zero-within 0.9; done
  "$VOXWARP" warp near.json bunny.vdb bunny_near.vdb --quiet
  check "bunny, a warp that moves nothing measurable: renormalised band matches the input ($("$VW_REF" levelset-quality bunny_near.vdb --against bunny.vdb "${bunny[@]}" || true))" \
    "$VW_REF" levelset-quality bunny_near.vdb --against bunny.vdb "${bunny[@]}" --min-zero-within 0.99
else
  echo "skip: no bunny level set (tests/data/fetch-meshes)"
fi
expect_error "a bad --levelset-finish is a usage error" 2 "levelset-finish" bad.vdb \
  "$VOXWARP" warp affine.json sphere.vdb bad.vdb --levelset-finish mesh
finish
