# The cage warps end to end: an affinely deformed cage (meshed by TetGen, interior points
# from the harmonic solve) gives the affine warp's volume for both "tets" and "mesh"
# (values within 1e-4, vw_ref compare), an undeformed cage the input itself, --save-tets
# writes meshes that give the same warp again through the .node/.ele path, and bad cages
# are refused with one line, exit 2 and nothing written.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make smooth-fog fog.vdb --radius 1.3 --voxel 0.08
python3 - <<'PY'
# the cube [-2, 2]^3, a 2x2 grid of quads per face; rest, affine and open copies
pts, index, tris = [], {}, []
def point(p):
    k = tuple(round(c, 9) for c in p)
    if k not in index: index[k] = len(pts); pts.append(p)
    return index[k]
for ax in range(3):
    a1, a2 = (ax + 1) % 3, (ax + 2) % 3
    for side in (-2.0, 2.0):
        for i in range(2):
            for j in range(2):
                v = []
                for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                    p = [0.0, 0.0, 0.0]; p[ax] = side; p[a1] = -2 + 2 * (i + di); p[a2] = -2 + 2 * (j + dj)
                    v.append(point(p))
                tris += [(v[0], v[1], v[2]), (v[0], v[2], v[3])]
M = [[1.1, 0.2, 0.0, 0.013], [-0.1, 0.9, 0.05, -0.021], [0.0, 0.1, 1.05, 0.017]]
aff = lambda p: [sum(M[r][c] * p[c] for c in range(3)) + M[r][3] for r in range(3)]
def write(name, P, T):
    with open(name, "w") as f:
        f.write("OFF\n%d %d 0\n" % (len(P), len(T)))
        for p in P: f.write("%.17g %.17g %.17g\n" % tuple(p))
        for t in T: f.write("3 %d %d %d\n" % t)
write("rest.off", pts, tris)
write("affine.off", [aff(p) for p in pts], tris)
write("open.off", pts, tris[1:])
write("fewer.off", pts[:-1], [t for t in tris if max(t) < len(pts) - 1])
with open("affine.json", "w") as f:
    f.write('{"voxwarp": 1, "warps": [{"type": "affine", "matrix": %s}]}\n' % M)
PY
cage() { printf '{"voxwarp": 1, "warps": [{"type": "%s", "cage": "%s", "deformed_cage": "%s"}]}\n' "$2" "$3" "$4" > "$1"; }
cage tets_affine.json tets rest.off affine.off
cage mesh_affine.json mesh rest.off affine.off
cage tets_rest.json tets rest.off rest.off
rc=0
"$VOXWARP" warp tets_affine.json fog.vdb tets.vdb --quiet --save-tets saved 2>err.txt || rc=$?
if [ $rc -ne 0 ] && grep -q "built without TetGen" err.txt; then
  echo "voxwarp built without TetGen: surface cages skipped"; exit 77
fi
check "tets warp ran" test $rc -eq 0
"$VOXWARP" warp affine.json fog.vdb affine.vdb --quiet
"$VOXWARP" warp mesh_affine.json fog.vdb mesh.vdb --quiet
"$VOXWARP" warp tets_affine.json fog.vdb tets_exact.vdb --quiet --exact
check "tets on an affine cage = the affine warp" "$VW_REF" compare tets.vdb affine.vdb --tol 1e-4
check "tets --exact on an affine cage = the affine warp" "$VW_REF" compare tets_exact.vdb affine.vdb --tol 1e-4
check "mesh on an affine cage = the affine warp" "$VW_REF" compare mesh.vdb affine.vdb --tol 1e-4
"$VOXWARP" warp tets_rest.json fog.vdb same.vdb --quiet
check "an undeformed cage returns the input" "$VW_REF" compare same.vdb fog.vdb --tol 0
for f in saved-rest.node saved-rest.ele saved-deformed.node saved-deformed.ele; do
  check "--save-tets wrote $f" test -s $f
done
printf '{"voxwarp": 1, "warps": [{"type": "tets", "mesh": {"node": "saved-rest.node", "ele": "saved-rest.ele"}, "deformed": "saved-deformed.node"}]}\n' > saved.json
"$VOXWARP" warp saved.json fog.vdb saved.vdb --quiet
check "the saved meshes give the same warp" "$VW_REF" compare saved.vdb tets.vdb --tol 0
cage open.json tets open.off open.off
cage fewer.json mesh rest.off fewer.off
expect_error "open cage" 2 "open.off: open cage" out.vdb "$VOXWARP" warp open.json fog.vdb out.vdb --save-tets bad
check "nothing saved for a bad cage" test ! -e bad-rest.node
expect_error "deformed cage with fewer vertices" 2 "fewer.off: .* vertices, but the rest cage" out.vdb \
  "$VOXWARP" warp fewer.json fog.vdb out.vdb
expect_error "--save-tets without a cage warp" 2 "no \"tets\" or \"mesh\" warp" out.vdb \
  "$VOXWARP" warp affine.json fog.vdb out.vdb --save-tets x
finish
