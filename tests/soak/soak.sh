# Soak (docs/reliability.md): one input warped SOAK_RUNS times with random feature scenes
# (random kinds, counts, weights, axes modes, strengths, seeds), each default-mode output
# checked against --exact with vw_ref compare (values within SOAK_TOL, at most SOAK_MISMATCH
# voxels of active-topology difference), every SOAK_VALGRIND_EVERY-th run also under
# valgrind --leak-check=full --error-exitcode=9, and SOAK_SIGNALS runs of a larger warp
# interrupted by SIGINT or SIGTERM at random moments (read, warp or write): each must end
# with status 1 and no output, or status 0 with a complete output (the signal came too
# late), never a temporary file left or a changed input. Prints the counts.
#
# Environment: VOXWARP, VW_REF, VW_SCRATCH (set by tests/soak/CMakeLists.txt), and
#   SOAK_RUNS (300), SOAK_SEED (1), SOAK_VALGRIND_EVERY (25; 0 = none), SOAK_SIGNALS (40),
#   SOAK_TOL (0.05), SOAK_MISMATCH (0.5% of the active voxels, at least 20), SOAK_THREADS (2).
set -uo pipefail
: "${VOXWARP:?}" "${VW_REF:?}" "${VW_SCRATCH:?}"
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
runs=${SOAK_RUNS:-300} seed=${SOAK_SEED:-1} vg_every=${SOAK_VALGRIND_EVERY:-25}
signals=${SOAK_SIGNALS:-40} tol=${SOAK_TOL:-0.05} threads=${SOAK_THREADS:-2}
rm -rf "$VW_SCRATCH" && mkdir -p "$VW_SCRATCH" && cd "$VW_SCRATCH" || exit 1
mkdir -p failures
start=$(date +%s)

"$VW_REF" make smooth-fog fog.vdb --radius 1 --voxel 0.05 >/dev/null || exit 1
cp fog.vdb fog_copy.vdb
active=$("$VW_REF" info fog.vdb | python3 -c "import json,sys; print(sum(g['active_voxels'] for g in json.load(sys.stdin)['grids']))")
mismatch=${SOAK_MISMATCH:-$(( active / 200 > 20 ? active / 200 : 20 ))}
echo "soak: $runs runs from seed $seed on fog.vdb ($active active voxels), tol $tol, max mismatch $mismatch"

# scene SEED FILE: a random, valid feature scene around the fog ball (radius 1 at the origin)
scene() {
  python3 - "$1" > "$2" <<'PY'
import json, math, random, sys
r = random.Random(int(sys.argv[1]))
def vec(s): return [round(r.uniform(-s, s), 4) for _ in range(3)]
def add(a, b): return [round(x + y, 4) for x, y in zip(a, b)]
def rot(v, ax, ang):  # Rodrigues
    n = math.sqrt(sum(x * x for x in ax)) or 1.0
    k = [x / n for x in ax]; c, s = math.cos(ang), math.sin(ang)
    kv = sum(a * b for a, b in zip(k, v))
    kx = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]]
    return [round(v[i] * c + kx[i] * s + k[i] * kv * (1 - c), 4) for i in range(3)]
def frame(n):  # n edge vectors, well conditioned
    ax, ang = vec(1), r.uniform(0, math.pi)
    base = [[1, 0, 0], [0, 1, 0], [0, 0, 1]][:n]
    return [rot([x * r.uniform(0.3, 1.2) for x in b], ax, ang) for b in base]
def moved(g, kind):  # target = source displaced, slightly rotated and scaled
    ax, ang, sc = vec(1), r.uniform(-0.4, 0.4), r.uniform(0.8, 1.25)
    d = vec(0.15)
    out = {}
    for k, v in g.items():
        out[k] = add(v, d) if k in ("origin", "from") else rot([x * sc for x in v], ax, ang)
    if kind == "segment":
        out["to"] = add(out["from"], rot([(a - b) * sc for a, b in zip(g["to"], g["from"])], ax, ang))
    return out
features = []
for _ in range(r.randint(1, 6)):
    kind = r.choice(["point", "segment", "rectangle", "box"])
    o = vec(0.9)
    if kind == "point":
        src = {"origin": o}
    elif kind == "segment":
        src = {"from": o, "to": add(o, frame(1)[0])}
    elif kind == "rectangle":
        u, v = frame(2); src = {"origin": o, "u": u, "v": v}
    else:
        u, v, w = frame(3); src = {"origin": o, "u": u, "v": v, "w": w}
    f = {"kind": kind, "source": src, "target": moved(src, kind)}
    if r.random() < 0.3: f["weight"] = {"a": round(r.uniform(0.05, 0.3), 3)}
    if r.random() < 0.2: f["strength"] = round(r.uniform(0.3, 1.0), 3)
    features.append(f)
warp = {"type": "features", "features": features,
        "weight": {"a": round(r.uniform(0.05, 0.3), 3), "b": round(r.uniform(1, 3), 2), "p": round(r.uniform(0, 1), 2)},
        "axes": r.choice(["perpendicular", "global"])}
print(json.dumps({"voxwarp": 1, "warps": [warp]}))
PY
}

ok=0 mismatched=0 failed=0 vg_runs=0 vg_errors=0 worst_diff=0 worst_mm=0
have_vg=0; command -v valgrind >/dev/null && [ "$vg_every" -gt 0 ] && have_vg=1
for ((i = 0; i < runs; ++i)); do
  s=$((seed + i))
  scene $s s.json
  rc=0; "$VOXWARP" warp s.json fog.vdb approx.vdb --threads $threads --quiet 2>err.txt || rc=$?
  rc2=0; "$VOXWARP" warp s.json fog.vdb exact.vdb --threads $threads --exact --quiet 2>>err.txt || rc2=$?
  if [ $rc -ne 0 ] || [ $rc2 -ne 0 ]; then
    failed=$((failed + 1)); cp s.json failures/fail_$s.json
    echo "FAIL seed $s: exit $rc / $rc2: $(head -c 300 err.txt)"
    continue
  fi
  line=$("$VW_REF" compare approx.vdb exact.vdb --tol "$tol" --max-mismatch "$mismatch")
  crc=$?
  read -r d mm < <(echo "$line" | python3 -c "
import re, sys
t = sys.stdin.read(); m = re.search(r'only_a=(\d+) only_b=(\d+) max_diff=(\S+)', t)
print(m.group(3), int(m.group(1)) + int(m.group(2))) if m else print('nan 0')")
  worst_diff=$(python3 -c "print(max(float('$worst_diff'), float('$d')))")
  [ "$mm" -gt "$worst_mm" ] && worst_mm=$mm
  if [ $crc -eq 0 ]; then ok=$((ok + 1))
  else mismatched=$((mismatched + 1)); cp s.json failures/mismatch_$s.json; echo "MISMATCH seed $s: $line"; fi
  if [ $have_vg -eq 1 ] && [ $((i % vg_every)) -eq 0 ]; then
    vg_runs=$((vg_runs + 1))
    vrc=0
    valgrind -q --leak-check=full --errors-for-leak-kinds=definite,indirect --error-exitcode=9 \
      --suppressions="$here/valgrind.supp" --log-file=vg_$s.log \
      "$VOXWARP" warp s.json fog.vdb vg.vdb --threads $threads --quiet 2>/dev/null || vrc=$?
    if [ $vrc -ne 0 ]; then
      vg_errors=$((vg_errors + 1)); cp s.json failures/valgrind_$s.json; cp vg_$s.log failures/
      echo "VALGRIND seed $s: exit $vrc (failures/vg_$s.log)"
    elif ! "$VW_REF" compare vg.vdb approx.vdb --tol 0 >/dev/null; then
      vg_errors=$((vg_errors + 1)); echo "VALGRIND seed $s: output differs from the plain run"
    fi
    rm -f vg_$s.log
  fi
  [ $(((i + 1) % 50)) -eq 0 ] && echo "soak: $((i + 1))/$runs runs, $ok ok, $mismatched mismatched, $failed failed, valgrind $vg_runs/$vg_errors ($(( $(date +%s) - start )) s)"
done
cmp -s fog.vdb fog_copy.vdb || { echo "FAIL: the input changed"; failed=$((failed + 1)); }

# ---- signals at random moments ------------------------------------------------------------
sig_exit1=0 sig_late=0 sig_bad=0 sig_early=0
if [ "$signals" -gt 0 ]; then
  "$VW_REF" make fog-sphere big.vdb --radius 2 --voxel 0.02 >/dev/null
  cp big.vdb big_copy.vdb
  printf '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]}]}\n' > rot.json
  "$VOXWARP" warp rot.json big.vdb ref.vdb --threads $threads --quiet   # warms the file cache
  t0=$(date +%s.%N)
  "$VOXWARP" warp rot.json big.vdb ref.vdb --threads $threads --quiet
  total=$(python3 -c "import time; print(round(time.time() - $t0, 3))")
  echo "signals: $signals runs, the uninterrupted warp takes $total s"
  mkdir -p sigdir
  for ((k = 0; k < signals; ++k)); do
    delay=$(python3 -c "import random; r = random.Random($seed * 7919 + $k); print(round(r.uniform(0.05, 1.1) * $total, 3))")
    sig=INT; [ $((k % 2)) -eq 1 ] && sig=TERM
    rm -f sigdir/out.vdb
    "$VOXWARP" warp rot.json big.vdb sigdir/out.vdb --threads $threads --quiet 2>sig_err.txt &
    pid=$!
    sleep "$delay"
    kill -s $sig $pid 2>/dev/null
    rc=0; wait $pid || rc=$?
    why=""
    if ls -a sigdir | grep -q vwtmp; then why="temporary file left: $(ls -a sigdir | tr '\n' ' ')"
    elif ! cmp -s big.vdb big_copy.vdb; then why="the input changed"
    elif [ $rc -eq 1 ] && [ -e sigdir/out.vdb ]; then why="exit 1 but sigdir/out.vdb exists"
    elif [ $rc -eq 1 ] && [ "$(grep -c . sig_err.txt)" -ne 1 ]; then why="exit 1 without one error line"
    elif [ $rc -eq 0 ] && ! "$VW_REF" compare sigdir/out.vdb ref.vdb --tol 0 >/dev/null; then why="exit 0 with a wrong output"
    elif [ $rc -eq $((128 + $(kill -l $sig))) ] && [ -e sigdir/out.vdb ]; then why="killed by SIG$sig with an output left"
    elif [ $rc -eq $((128 + $(kill -l $sig))) ] && [ "$(grep -c . sig_err.txt)" -ne 0 ]; then why="killed by SIG$sig after it had started"
    elif [ $rc -ne 0 ] && [ $rc -ne 1 ] && [ $rc -ne $((128 + $(kill -l $sig))) ]; then why="exit $rc"
    fi
    if [ -n "$why" ]; then sig_bad=$((sig_bad + 1)); echo "SIGNAL FAIL: SIG$sig after $delay s: $why ($(cat sig_err.txt))"
    elif [ $rc -eq 0 ]; then sig_late=$((sig_late + 1)); echo "signal: SIG$sig after $delay s: finished first (exit 0, full output) $(cat sig_err.txt)"
    elif [ $rc -ne 1 ]; then
      # the signal came while the process was still loading its libraries, before main()
      # installed the handler: the default action, nothing written (checked above)
      sig_early=$((sig_early + 1)); echo "signal: SIG$sig after $delay s: before the handler was installed (exit $rc, nothing written)"
    else sig_exit1=$((sig_exit1 + 1)); echo "signal: SIG$sig after $delay s: exit 1 ($(cat sig_err.txt))"; fi
    rm -f sigdir/out.vdb
  done
fi

secs=$(( $(date +%s) - start ))
echo "soak summary: runs=$runs ok=$ok mismatched=$mismatched failed=$failed worst_max_diff=$worst_diff worst_topology_mismatch=$worst_mm valgrind_runs=$vg_runs valgrind_errors=$vg_errors signals=$signals interrupted=$sig_exit1 finished_first=$sig_late before_handler=$sig_early signal_failures=$sig_bad seconds=$secs"
[ $failed -eq 0 ] && [ $mismatched -eq 0 ] && [ $vg_errors -eq 0 ] && [ $sig_bad -eq 0 ]
