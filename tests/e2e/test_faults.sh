# Faults (docs/reliability.md): SIGINT and SIGTERM during a warp, a full disk, a read-only
# output folder, empty grids, NaN and infinite voxel values, hostile scenes (wrong types,
# missing fields, unknown keys, huge arrays, deep nesting, non-finite numbers, degenerate
# features) and memory limits. Every failure: the documented status, one "voxwarp:" line
# naming what is at fault, no output, no temporary file, the input untouched.
# A tmpfs mount (the full disk) needs root or CAP_SYS_ADMIN; without it that part is
# skipped. The read-only folder needs a non-root user (setpriv to nobody when run as root).
umount "${VW_SCRATCH:?}/full" 2>/dev/null || true
source "$(dirname "$0")/lib.sh"
# tests/fuzz/vw_fault_make, from voxwarp's build or (sanitizer passes) the reference tool's
make_vdb=""
for m in "$(dirname "$VOXWARP")/tests/fuzz/vw_fault_make" "$(dirname "$VW_REF")/../fuzz/vw_fault_make"; do
  [ -x "$m" ] && { make_vdb="$m"; break; }
done
# no_leftovers DIR: no temporary file of voxwarp's in DIR
no_leftovers() { ! ls -a "$1" | grep -q vwtmp; }
one_line() { [ "$(grep -c . "$1")" -eq 1 ] && grep -q '^voxwarp: ' "$1"; }

"$VW_REF" make fog-sphere in.vdb
cp in.vdb in_copy.vdb
affine_scene shift.json "[[1,0,0,0.05],[0,1,0,0],[0,0,1,0]]"
affine_scene rotation.json "[[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]"

# ---- signals -------------------------------------------------------------------------------
# A warp of ~15M output voxels: about 1-2 s on two idle cores (longer on a loaded machine).
"$VW_REF" make fog-sphere big.vdb --radius 3 --voxel 0.02
cp big.vdb big_copy.vdb
mkdir -p sig
"$VOXWARP" warp rotation.json big.vdb sig/ref.vdb --threads 2 --quiet --stats sig/stats.json
rm -f sig/ref.vdb
# seconds from the start to the middle of the warp phase, from the calibration run
mid=$(python3 -c "import json; s=json.load(open('sig/stats.json'))['seconds']; print(round(s['read'] + 0.4 * s['warp'], 3))")
# half way through the read (SIGINT before voxwarp installs its handler would be ignored:
# background jobs of a non-interactive shell start with SIGINT ignored)
early=$(python3 -c "import json; s=json.load(open('sig/stats.json'))['seconds']; print(round(max(0.2, 0.5 * s['read']), 3))")
echo "calibration: $(tr -d ' \n' < sig/stats.json)"
# handler_installed PID SIGNAL: waits (up to 10 s) until the process catches SIGNAL
# (/proc/PID/status SigCgt); 1 if it never does or has exited. Until then the signal
# would be ignored, so on a loaded machine a fixed delay could land before it.
handler_installed() {
  local pid="$1" bit=$(( $(kill -l "$2") - 1 )) i cgt
  for i in $(seq 1000); do
    cgt=$(awk '/^SigCgt:/ {print $2}' "/proc/$pid/status" 2>/dev/null) || return 1
    [ -n "$cgt" ] || return 1
    if (( (16#$cgt >> bit) & 1 )); then return 0; fi
    sleep 0.01
  done
  return 1
}
# interrupt DESCRIPTION DELAY SIGNAL [SECOND_SIGNAL_AFTER]: DELAY counts from the moment
# voxwarp's handler is in place
interrupt() {
  local what="$1" delay="$2" sig="$3" again="${4:-}"
  rm -f sig/out.vdb sig/err.txt
  "$VOXWARP" warp rotation.json big.vdb sig/out.vdb --threads 2 --quiet 2>sig/err.txt &
  local pid=$! rc=0
  handler_installed $pid "$sig" || true
  sleep "$delay"
  if ! kill -0 $pid 2>/dev/null; then
    wait $pid || true
    echo "skip: $what: the warp ended before the signal (machine too fast?)"
    return
  fi
  kill -s "$sig" $pid
  if [ -n "$again" ]; then sleep "$again"; kill -s "$sig" $pid 2>/dev/null || true; fi
  wait $pid || rc=$?
  if [ $rc -ne 1 ]; then bad "$what: exit $rc, expected 1 ($(cat sig/err.txt))"
  elif ! one_line sig/err.txt; then bad "$what: stderr '$(cat sig/err.txt)' is not one voxwarp: line"
  elif [ -e sig/out.vdb ]; then bad "$what: sig/out.vdb was left behind"
  elif ! no_leftovers sig; then bad "$what: a temporary file was left: $(ls -a sig | tr '\n' ' ')"
  elif ! cmp -s big.vdb big_copy.vdb; then bad "$what: the input changed"
  else ok "$what (exit 1: $(cat sig/err.txt))"; fi
}
interrupt "SIGINT while reading" "$early" INT
interrupt "SIGINT during the warp" "$mid" INT
interrupt "SIGTERM during the warp" "$mid" TERM
interrupt "two SIGINTs (the second exits at once)" "$mid" INT 0.05
check "an interrupted warp names the signal and the output it did not write" \
  bash -c '"$0" warp rotation.json big.vdb sig/out.vdb --threads 2 --quiet 2>sig/err.txt & p=$!; sleep '"$mid"'; kill -INT $p; wait $p; grep -q "interrupted by SIGINT; sig/out.vdb not written" sig/err.txt' "$VOXWARP"
rm -f sig/out.vdb

# ---- a full disk ----------------------------------------------------------------------------
mkdir -p full
if mount -t tmpfs -o size=64k tmpfs full 2>/dev/null; then
  trap 'umount "$VW_SCRATCH/full" 2>/dev/null || true' EXIT
  expect_error "full disk: the output does not fit" 1 "full/out.vdb: .*No space left on device" full/out.vdb \
    "$VOXWARP" warp shift.json in.vdb full/out.vdb --quiet
  check "full disk: the input is intact" cmp in.vdb in_copy.vdb
  # an existing OUT survives a failed replacement
  printf 'old output\n' > full/old.vdb
  cp full/old.vdb old_copy.vdb
  rc=0; "$VOXWARP" warp shift.json in.vdb full/old.vdb --quiet 2>err.txt || rc=$?
  check "full disk: an existing output is left as it was (exit $rc: $(cat err.txt))" \
    bash -c "[ $rc -eq 1 ] && cmp -s full/old.vdb old_copy.vdb && ! ls -a full | grep -q vwtmp"
  rm -f full/old.vdb
  # the disk already full to the last byte
  dd if=/dev/zero of=full/filler bs=1k count=64 status=none 2>/dev/null || true
  expect_error "full disk: not a byte free" 1 "full/out.vdb" full/out.vdb \
    "$VOXWARP" warp shift.json in.vdb full/out.vdb --quiet
  # statistics that do not fit: the output is written elsewhere, the run fails clearly
  rm -f out_stats.vdb
  rc=0; "$VOXWARP" warp shift.json in.vdb out_stats.vdb --stats full/stats.json --quiet 2>err.txt || rc=$?
  check "full disk: --stats that do not fit fail with one line naming them (exit $rc: $(cat err.txt))" \
    bash -c "[ $rc -eq 1 ] && [ \"\$(grep -c . err.txt)\" -eq 1 ] && grep -q 'full/stats.json' err.txt"
  check "full disk: no partial or empty --stats file is left" \
    bash -c "[ ! -e full/stats.json ] && ! ls -a full | grep -q vwtmp"
  rm -f full/filler full/stats.json out_stats.vdb
  umount full && trap - EXIT
else
  echo "skip: full disk (mount -t tmpfs not permitted here)"
fi

# ---- a read-only output folder (as a user who is not root) -----------------------------------
mkdir -p ro && chmod 555 ro
as_user=""
if [ "$(id -u)" -ne 0 ]; then as_user=" "
elif command -v setpriv >/dev/null && setpriv --reuid=nobody --regid=nogroup --clear-groups true 2>/dev/null \
     && setpriv --reuid=nobody --regid=nogroup --clear-groups test -r in.vdb -a -x "$VOXWARP"; then
  as_user="setpriv --reuid=nobody --regid=nogroup --clear-groups"
fi
if [ -n "$as_user" ]; then
  expect_error "read-only output folder" 1 "ro/out.vdb: output folder ro is not writable" ro/out.vdb \
    $as_user "$VOXWARP" warp shift.json in.vdb ro/out.vdb --quiet
  mkdir -p rw && chmod 777 rw && chmod 000 in_copy.vdb
  expect_error "unreadable input" 1 "in_copy.vdb" rw/out.vdb \
    $as_user "$VOXWARP" warp shift.json in_copy.vdb rw/out.vdb --quiet
  chmod 644 in_copy.vdb
else
  echo "skip: read-only folder (running as root and cannot switch to nobody)"
fi
chmod 755 ro

# ---- empty grids, NaN and infinite values ----------------------------------------------------
if [ -n "$make_vdb" ]; then
  "$make_vdb" empty empty.vdb
  "$make_vdb" nonfinite nonfinite.vdb
  "$make_vdb" nan-background nanbg.vdb
  "$make_vdb" multi5 multi5.vdb
  check "empty grid: affine warp" "$VOXWARP" warp rotation.json empty.vdb empty_out.vdb --quiet
  check "empty grid: the output holds the empty grid \"density\"" \
    bash -c "'$VW_REF' info empty_out.vdb | tr -d ' \n' | grep -q '\"name\":\"density\".*\"active_voxels\":0'"
  check "empty grid: feature warp" "$VOXWARP" warp "$VW_SRC/scenes/bend-segments.json" empty.vdb empty_out2.vdb --quiet
  check "empty grid: --exact feature warp" "$VOXWARP" warp "$VW_SRC/scenes/squash-boxes.json" empty.vdb empty_out3.vdb --exact --quiet
  for input in nonfinite nanbg; do
    for sampler in point linear quadratic; do
      check "$input values, affine, $sampler: no crash" "$VOXWARP" warp rotation.json $input.vdb nf_out.vdb --sampler $sampler --quiet
      check "$input values, features, $sampler: no crash" "$VOXWARP" warp "$VW_SRC/scenes/pull-points.json" $input.vdb nf_out.vdb --sampler $sampler --quiet
    done
    check "$input values, --conserve-mass --exact: no crash" "$VOXWARP" warp "$VW_SRC/scenes/twist-rectangles.json" $input.vdb nf_out.vdb --conserve-mass --exact --quiet
  done
  check "vec3, covariant, bool and int grids together" "$VOXWARP" warp "$VW_SRC/scenes/bend-segments.json" multi5.vdb multi_out.vdb --quiet
else
  echo "skip: empty grids and NaN/inf values (tests/fuzz/vw_fault_make not built)"
fi
# An empty grid made with voxwarp alone: a translation so far that every voxel lands beyond
# the index range voxwarp samples (1e9) -- it must end quickly, not loop over 1e9^3 voxels.
affine_scene far.json "[[1,0,0,1.5e8],[0,1,0,0],[0,0,1,0]]"
expect_error "a translation beyond voxwarp's index range is refused" 1 \
  "grid \"density\": the warped grid would lie entirely beyond output index" far_out.vdb \
  timeout -k 5 10 "$VOXWARP" warp far.json in.vdb far_out.vdb --quiet
# A point feature pulled 1e5 world units away on every axis: the output domain bound spans it, more
# than voxwarp searches; refused at once, with the box in the message.
printf '%s\n' '{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "point", "source": {"origin": [0,0,0]}, "target": {"origin": [1e5,1e5,1e5]}},
  {"kind": "point", "source": {"origin": [0,1,0]}, "target": {"origin": [0,1,0]}}]}]}' > farpoint.json
expect_error "a feature pulled 1e5 units away (the domain bound: 1e16 voxels) is refused" 1 \
  "the output could reach index box .* more than voxwarp searches" far_out.vdb \
  timeout -k 5 20 "$VOXWARP" warp farpoint.json in.vdb far_out.vdb --quiet

# ---- hostile scenes: exit 2, one line naming the JSON path -----------------------------------
scene_error() { # scene_error DESCRIPTION FRAGMENT JSON_TEXT
  printf '%s\n' "$3" > bad.json
  expect_error "$1" 2 "$2" out.vdb "$VOXWARP" warp bad.json in.vdb out.vdb --quiet
}
f_point='{"kind": "point", "source": {"origin": [0,0,0]}, "target": {"origin": [0.1,0,0]}}'
scene_error "wrong type: warps is an object" "bad.json: warps: expected an array, got an object" '{"voxwarp": 1, "warps": {}}'
scene_error "wrong type: version is a string" "bad.json: voxwarp: unsupported scene version" '{"voxwarp": "1", "warps": []}'
scene_error "wrong type: origin is a string" "warps\[0\].features\[0\].source.origin: expected an array of 3 numbers" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "source": {"origin": "here"}, "target": {"origin": [0,0,0]}}]}]}'
scene_error "wrong type: a coordinate is a boolean" "warps\[0\].features\[0\].target.origin\[2\]: expected a number, got a boolean" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "source": {"origin": [0,0,0]}, "target": {"origin": [0,0,true]}}]}]}'
scene_error "wrong type: the feature kind is a number" "warps\[0\].features\[0\].kind: expected one of point" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": 3, "source": {"origin": [0,0,0]}, "target": {"origin": [0,0,0]}}]}]}'
scene_error "missing field: the version" "bad.json: voxwarp: missing" '{"warps": []}'
scene_error "missing field: a feature's target" "warps\[0\].features\[0\].target: missing" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "source": {"origin": [0,0,0]}}]}]}'
scene_error "missing field: a segment's to" "warps\[0\].features\[0\].source.to: missing" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "segment", "source": {"from": [0,0,0]}, "target": {"from": [0,0,0], "to": [1,0,0]}}]}]}'
scene_error "missing field: the matrix" "warps\[0\].matrix: missing" '{"voxwarp": 1, "warps": [{"type": "affine"}]}'
scene_error "unknown key at the top" "bad.json: frobnicate: unknown key" '{"voxwarp": 1, "warps": [], "frobnicate": 1}'
scene_error "unknown key in a geometry" "warps\[0\].features\[0\].source.radius: unknown key" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "source": {"origin": [0,0,0], "radius": 1}, "target": {"origin": [0,0,0]}}]}]}'
scene_error "unknown key in a weight" "warps\[0\].weight.c: unknown key" \
  "{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", \"weight\": {\"c\": 1}, \"features\": [$f_point]}]}"
python3 - "$f_point" > huge.json <<'PY'
import sys
f = sys.argv[1]
print('{"voxwarp": 1, "warps": [{"type": "features", "features": [' + ", ".join([f] * 200000) + ']}]}')
PY
expect_error "a 200000-element features array is refused" 2 "huge.json: warps\[0\].features: too many elements (200000; at most 100000)" out.vdb \
  "$VOXWARP" warp huge.json in.vdb out.vdb --quiet
python3 -c "print('{\"voxwarp\": 1, \"warps\": [' + ','.join(['{\"type\": \"affine\", \"matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0]]}'] * 300) + ']}')" > many.json
expect_error "300 warps are refused" 2 "many.json: warps: too many elements (300; at most 256)" out.vdb \
  "$VOXWARP" warp many.json in.vdb out.vdb --quiet
python3 -c "print('[' * 100000 + ']' * 100000)" > deep.json
expect_error "100000 nested arrays" 2 "deep.json: line 1, column [0-9]*: invalid JSON: maximum parsing depth" out.vdb \
  "$VOXWARP" warp deep.json in.vdb out.vdb --quiet
python3 -c "print('{\"voxwarp\": 1, \"warps\": [], \"comment\": ' + '{\"a\": ' * 100000 + '1' + '}' * 100000 + '}')" > deepobj.json
expect_error "100000 nested objects" 2 "deepobj.json: line 1, column [0-9]*: invalid JSON: maximum parsing depth" out.vdb \
  "$VOXWARP" warp deepobj.json in.vdb out.vdb --quiet
scene_error "1e999" "bad.json: line 1, column [0-9]*: invalid JSON: real number overflow" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1e999,0,0,0],[0,1,0,0],[0,0,1,0]]}]}'
scene_error "-1e999 in a feature" "bad.json: line 1, column [0-9]*: invalid JSON: real number overflow" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "source": {"origin": [-1e999,0,0]}, "target": {"origin": [0,0,0]}}]}]}'
scene_error "NaN is not JSON" "bad.json: line 1" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[NaN,0,0,0],[0,1,0,0],[0,0,1,0]]}]}'
scene_error "a huge integer" "bad.json: line 1, column [0-9]*: invalid JSON: too big integer" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,123456789012345678901234567890],[0,1,0,0],[0,0,1,0]]}]}'
scene_error "degenerate: zero-length segment" "warps\[0\].features\[0\].target.to: zero-length segment" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "segment", "source": {"from": [0,0,0], "to": [0,1,0]}, "target": {"from": [1,1,1], "to": [1,1,1]}}]}]}'
scene_error "degenerate: rectangle with parallel sides" "warps\[0\].features\[0\].target.v: degenerate rectangle" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "rectangle", "source": {"origin": [0,0,0], "u": [1,0,0], "v": [0,1,0]}, "target": {"origin": [0,0,0], "u": [1,1,0], "v": [-2,-2,0]}}]}]}'
scene_error "degenerate: flat box" "warps\[0\].features\[0\].source.w: degenerate box" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "box", "source": {"origin": [0,0,0], "u": [1,0,0], "v": [0,1,0], "w": [1,1,0]}, "target": {"origin": [0,0,0], "u": [1,0,0], "v": [0,1,0], "w": [0,0,1]}}]}]}'
scene_error "degenerate: weight a = 0" "warps\[0\].weight.a: must be > 0" \
  "{\"voxwarp\": 1, \"warps\": [{\"type\": \"features\", \"weight\": {\"a\": 0}, \"features\": [$f_point]}]}"
scene_error "degenerate: weight b < 0" "warps\[0\].features\[0\].weight.b: must be >= 0" \
  '{"voxwarp": 1, "warps": [{"type": "features", "features": [{"kind": "point", "weight": {"b": -1}, "source": {"origin": [0,0,0]}, "target": {"origin": [0,0,0]}}]}]}'
scene_error "degenerate: singular matrix" "warps\[0\].matrix: singular matrix" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,0],[2,0,0,0],[0,0,1,0]]}]}'
scene_error "degenerate: keyframes that do not increase" "warps\[0\].matrix\[0\]\[3\].keys\[1\]\[0\]: key frames must increase" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,{"keys": [[1,0],[1,2]]}],[0,1,0,0],[0,0,1,0]]}]}'
scene_error "degenerate: no keyframes" "warps\[0\].matrix\[0\]\[3\].keys: needs at least one" \
  '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,{"keys": []}],[0,1,0,0],[0,0,1,0]]}]}'
# A weight exponent whose l^p overflows: every weight is inf, every mapped point NaN, and
# the output silently empty. It must be refused (exit 2 naming weight.p) or warp correctly.
printf '%s\n' '{"voxwarp": 1, "warps": [{"type": "features", "weight": {"p": 1000}, "features": [
  {"kind": "segment", "source": {"from": [0,-1,0], "to": [0,3,0]}, "target": {"from": [0,-1,0], "to": [0.2,3,0]}},
  {"kind": "point", "source": {"origin": [1,0,0]}, "target": {"origin": [1.1,0,0]}}]}]}' > bigp.json
rc=0; "$VOXWARP" warp bigp.json in.vdb bigp_out.vdb --quiet 2>err.txt || rc=$?
check "weight.p = 1000 (l^p = inf) warps the volume (exit $rc: $(cat err.txt))" \
  bash -c "[ $rc -eq 0 ] && ! '$VW_REF' info bigp_out.vdb | grep -q '\"active_voxels\": 0,'"
# ... and the same as p = 1000 with every length scaled down to keep l^p finite would give:
# ŵ depends only on differences of ln w, so the output must equal --exact's.
"$VOXWARP" warp bigp.json in.vdb bigp_exact.vdb --exact --quiet
check "weight.p = 1000: default mode within tolerance of --exact" \
  "$VW_REF" compare bigp_out.vdb bigp_exact.vdb --tol 0.05 --max-mismatch 50
check "a line break in a JSON key does not split the error message" \
  bash -c "printf '{\"voxwarp\": 1, \"warps\": [], \"a\\\\nb\": 1}' > nl.json; '$VOXWARP' warp nl.json in.vdb out.vdb 2>err.txt; [ \$(wc -l < err.txt) -eq 1 ]"

# ---- limits ------------------------------------------------------------------------------
expect_error "--max-memory 1M is refused with the estimate" 1 "warp would need about [0-9.]* MiB, more than --max-memory 1 MiB" out.vdb \
  "$VOXWARP" warp "$VW_SRC/scenes/bend-segments.json" big.vdb out.vdb --max-memory 1M --quiet
expect_error "--max-voxels 1000 is refused with the estimate" 1 "about [0-9]* active voxels, more than --max-voxels 1000" out.vdb \
  "$VOXWARP" warp rotation.json big.vdb out.vdb --max-voxels 1000 --quiet
expect_error "--max-memory 0 is bad usage" 2 "--max-memory: expected a positive size" out.vdb \
  "$VOXWARP" warp rotation.json in.vdb out.vdb --max-memory 0
expect_error "--threads 0 is bad usage" 2 "--threads: expected a whole number in 1..1024" out.vdb \
  "$VOXWARP" warp rotation.json in.vdb out.vdb --threads 0
if [ -n "$make_vdb" ]; then
  "$make_vdb" huge-tile huge.vdb   # 10 KB on disk, one active 4096^3 tile: 6.9e10 voxels
  expect_error "a 10 KB file with a 4096^3 active tile is refused by default (this machine's memory)" 1 \
    "warp would need about [0-9]* MiB, more than this machine's memory [0-9]* MiB" huge_out.vdb \
    timeout -k 5 8 "$VOXWARP" warp rotation.json huge.vdb huge_out.vdb --quiet
  expect_error "the 4096^3 tile is refused with --max-memory 1G" 1 "more than --max-memory 1024 MiB" huge_out.vdb \
    "$VOXWARP" warp rotation.json huge.vdb huge_out.vdb --max-memory 1G --quiet
fi
check "the inputs were never touched" bash -c "cmp in.vdb in_copy.vdb && cmp big.vdb big_copy.vdb"
finish
