# The cage warps end to end: an affinely deformed cage (meshed by TetGen, interior points
# from the harmonic solve) gives the affine warp's volume for both "tets" and "mesh"
# (values within 1e-4, vw_ref compare), an undeformed cage the input itself, --save-tets
# writes meshes that give the same warp again through the .node/.ele path, and bad cages
# are refused with one line, exit 2 and nothing written.
#
# First (no TetGen needed): a coordinate volume (vw_ref make-coords: float grids x, y, z of
# world coordinates) warped by a twisted structured .node/.ele mesh and checked against the
# contract's forward map written independently in vw_ref (forward-check, ref_tets.cpp):
# |F(x) − y| <= 1e-3 voxels with --exact, within the tolerance by default; a mesh with
# inverted tetrahedra (a fold) counts exactly the output voxels inside them (--stats).
source "$(dirname "$0")/lib.sh"
"$VW_REF" make-coords coords.vdb --voxel 0.1 --half 1.8
python3 - <<'PY'
# about [-1.5, 1.5]^3 in 4^3 cubes, each split in 6 tetrahedra along its diagonal (Kuhn); the
# deformed points twisted about z (0.35 rad per unit) and bent (x += 0.08 z^2): not affine.
# fold: the same mesh with its centre point pushed past its neighbours (inverted tets).
import itertools, math
n, h = 4, 0.75
idx = lambda i, j, k: (i * (n + 1) + j) * (n + 1) + k
o = (-1.4877, -1.4929, -1.4963)  # off the voxel lattice: no voxel centre on a face
P = [(o[0] + h * i, o[1] + h * j, o[2] + h * k) for i in range(n + 1) for j in range(n + 1) for k in range(n + 1)]
T = []
for i, j, k in itertools.product(range(n), repeat=3):
    for perm in itertools.permutations(range(3)):
        c = [i, j, k]; t = [idx(*c)]
        for a in perm:
            c[a] += 1; t.append(idx(*c))
        T.append(t)
def twist(p):
    x, y, z = p; a = 0.35 * z
    return (x * math.cos(a) - y * math.sin(a) + 0.08 * z * z, x * math.sin(a) + y * math.cos(a), z)
def node(name, pts):
    with open(name, "w") as f:
        f.write("%d 3 0 0\n" % len(pts))
        for i, p in enumerate(pts): f.write("%d %.17g %.17g %.17g\n" % ((i,) + tuple(p)))
with open("grid.ele", "w") as f:
    f.write("%d 4 0\n" % len(T))
    for i, t in enumerate(T): f.write("%d %d %d %d %d\n" % ((i,) + tuple(t)))
node("grid.node", P)
node("twisted.node", [twist(p) for p in P])
F = list(P); F[idx(2, 2, 2)] = (1.13, 0.23, 0.17)  # past its neighbours at x = 0.76: those tets invert
node("fold.node", F)
# the output voxels (the coordinate volume's lattice, voxel 0.1, [-1.8, 1.8]^3) whose
# centres lie in an inverted deformed tetrahedron
def det(a, b, c):
    return a[0]*(b[1]*c[2]-b[2]*c[1]) - a[1]*(b[0]*c[2]-b[2]*c[0]) + a[2]*(b[0]*c[1]-b[1]*c[0])
sub = lambda a, b: tuple(a[q] - b[q] for q in range(3))
inv, folded = 0, set()
for t in T:
    r = [P[v] for v in t]; d = [F[v] for v in t]
    sr = det(sub(r[1], r[0]), sub(r[2], r[0]), sub(r[3], r[0]))
    sd = det(sub(d[1], d[0]), sub(d[2], d[0]), sub(d[3], d[0]))
    if sr * sd >= 0: continue
    inv += 1
    lo = [math.floor(min(p[q] for p in d) / 0.1) for q in range(3)]
    hi = [math.ceil(max(p[q] for p in d) / 0.1) for q in range(3)]
    for v in itertools.product(*[range(lo[q], hi[q] + 1) for q in range(3)]):
        y = tuple(0.1 * v[q] for q in range(3)); e = sub(y, d[0])
        e1, e2, e3 = sub(d[1], d[0]), sub(d[2], d[0]), sub(d[3], d[0])
        l1, l2, l3 = det(e, e2, e3) / sd, det(e1, e, e3) / sd, det(e1, e2, e) / sd
        if min(l1, l2, l3, 1 - l1 - l2 - l3) >= 0 and max(abs(q) for q in v) <= 18: folded.add(v)
assert inv > 0
open("fold_expected.txt", "w").write("%d %d\n" % (inv, len(folded)))
PY
mesh_scene() { printf '{"voxwarp": 1, "warps": [{"type": "tets", "mesh": {"node": "grid.node", "ele": "grid.ele"}, "deformed": "%s"}]}\n' "$2" > "$1"; }
mesh_scene twisted.json twisted.node
mesh_scene fold.json fold.node
for mode in exact default; do
  flag=""; limit=0.001
  [ "$mode" = exact ] && flag="--exact"
  [ "$mode" = default ] && limit=0.1
  "$VOXWARP" warp twisted.json coords.vdb "c_twisted_$mode.vdb" $flag --quiet --stats "s_twisted_$mode.json"
  check "tets, twisted .node/.ele mesh ($mode): |F(x) - y| <= $limit voxels at every output voxel" \
    "$VW_REF" forward-check twisted.json "c_twisted_$mode.vdb" --voxel 0.1 --half 1.8 --max-error "$limit"
  "$VOXWARP" warp fold.json coords.vdb "c_fold_$mode.vdb" $flag --quiet --stats "s_fold_$mode.json"
  check "tets, a folded mesh ($mode): --stats counts the voxels in its inverted tetrahedra" \
    python3 -c 'import json,sys; s=json.load(open(sys.argv[1]))["inverse"]; n=int(open("fold_expected.txt").read().split()[1]); print("folded", s["folded_voxels"], "expected", n); sys.exit(0 if s["folded_voxels"]==n and s["solves"]==0 else 1)' "s_fold_$mode.json"
done
check "tets, twisted mesh: no fold reported" \
  python3 -c 'import json,sys; s=json.load(open("s_twisted_exact.json"))["inverse"]; sys.exit(0 if s["folded_voxels"]==0 else 1)'
check "tets, default mode evaluates less than --exact" \
  python3 -c 'import json,sys; a=json.load(open("s_twisted_default.json")); b=json.load(open("s_twisted_exact.json")); print(a["mapping_evaluations"], b["mapping_evaluations"]); sys.exit(0 if 4*a["mapping_evaluations"]<b["mapping_evaluations"] else 1)'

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
import math
tw = lambda p: [p[0] * math.cos(0.3 * p[2]) - p[1] * math.sin(0.3 * p[2]), p[0] * math.sin(0.3 * p[2]) + p[1] * math.cos(0.3 * p[2]), p[2]]
write("twisted.off", [tw(p) for p in pts], tris)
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
  # VOXWARP_TETGEN=OFF: the .node/.ele checks above are what this build can do
  check "without TetGen a surface cage is refused in one line" grep -q '^voxwarp: .*rest.off: .*without TetGen' err.txt
  echo "voxwarp built without TetGen: the surface-cage checks below are skipped"
  finish; exit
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
# a twisted surface cage meshed by TetGen, on the coordinate volume, against the meshes it
# used (--save-tets) read by vw_ref's own forward map
cage tets_twisted.json tets rest.off twisted.off
"$VOXWARP" warp tets_twisted.json coords.vdb c_cage.vdb --exact --quiet --save-tets tw
check "tets, a twisted TetGen cage (exact): |F(x) - y| <= 0.001 voxels at every output voxel" \
  "$VW_REF" forward-check tets_twisted.json c_cage.vdb --voxel 0.1 --half 1.8 --max-error 0.001 --tets tw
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
