# Replays through the ordinary voxwarp command (not the fuzz build):
#   - every input a fuzzer ever crashed on (regressions/scene/*, regressions/vdb/*): exit
#     status 1 or 2 with exactly one "voxwarp:" line on stderr (or 0 for the valid inputs
#     that regressions/valid.txt lists), never a crash (a status above 2 or a signal) nor a
#     hang, no output file after a failure, no temporary file. Inputs listed in
#     regressions/known.txt hit open bugs: reported as KNOWN BUG, not counted as failures;
#   - every seed corpus entry: status 0, 1 or 2 (one line when not 0), never a crash.
# Environment: VOXWARP, VW_FAULT_MAKE, VW_SRC, VW_SCRATCH (set by tests/fuzz/CMakeLists.txt).
set -uo pipefail
: "${VOXWARP:?}" "${VW_FAULT_MAKE:?}" "${VW_SRC:?}" "${VW_SCRATCH:?}"
rm -rf "$VW_SCRATCH" && mkdir -p "$VW_SCRATCH" && cd "$VW_SCRATCH" || exit 1
fuzz="$VW_SRC/tests/fuzz"
checks=0 failed=0 known=0
reg="$fuzz/regressions"
listed() { grep -q "^$2\( \|\$\)" "$reg/$1" 2>/dev/null; } # listed LIST FILE
"$VW_FAULT_MAKE" fog in.vdb || exit 1
printf '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[0.8660254,-0.5,0,0.0123],[0.5,0.8660254,0,-0.031],[0,0,1,0.047]]}]}\n' > affine.json

# run WHAT ALLOWED_STATUSES KNOWN voxwarp-args...: never a hang (120 s; 5 s for a known
# bug), never a crash
run() {
  local what="$1" allowed="$2" is_known="$3"; shift 3
  local rc=0 limit=120
  [ -n "$is_known" ] && limit=5
  rm -f out.vdb
  timeout -k 5 $limit "$VOXWARP" "$@" --quiet 2>err.txt >/dev/null || rc=$?
  checks=$((checks + 1))
  local lines; lines=$(grep -c . err.txt)
  local why=""
  if [ $rc -eq 124 ] || [ $rc -eq 137 ]; then why="timed out"
  elif [[ " $allowed " != *" $rc "* ]]; then why="exit $rc (allowed: $allowed)"
  elif [ $rc -ne 0 ] && { [ "$lines" -ne 1 ] || ! grep -q '^voxwarp: ' err.txt; }; then why="stderr is not one voxwarp: line"
  elif [ $rc -ne 0 ] && [ -e out.vdb ]; then why="out.vdb left behind"
  elif ls -a | grep -q vwtmp; then why="a temporary file was left"
  fi
  if [ -n "$why" ] && [ -n "$is_known" ]; then
    known=$((known + 1))
    echo "KNOWN BUG ($is_known): $what: $why"
  elif [ -n "$why" ]; then
    failed=$((failed + 1))
    echo "FAIL: $what: $why: $(head -c 600 err.txt)"
  else
    echo "ok: $what: exit $rc $(head -c 200 err.txt)${is_known:+ (known bug $is_known fixed? remove it from known.txt)}"
  fi
  rm -f out.vdb .*vwtmp* 2>/dev/null
}

shopt -s nullglob
kept() { # kept KIND FILE: the allowed statuses and the known bug of a kept input
  local name="$1/$(basename "$2")" allowed="1 2"
  listed valid.txt "$name" && allowed="0 1 2"
  echo "$allowed|$(grep "^$name " "$reg/known.txt" 2>/dev/null | awk '{print $2}')"
}
for f in "$reg"/scene/*; do
  IFS='|' read -r allowed bug <<< "$(kept scene "$f")"
  frames="0 2.5"
  [ -n "$bug" ] && frames="0"
  for frame in $frames; do
    run "kept scene $(basename "$f") --frame $frame" "$allowed" "$bug" warp "$f" in.vdb out.vdb --frame $frame --threads 2
  done
done
for f in "$reg"/vdb/*; do
  IFS='|' read -r allowed bug <<< "$(kept vdb "$f")"
  run "kept vdb $(basename "$f")" "$allowed" "$bug" warp affine.json "$f" out.vdb --threads 2
done
for f in "$fuzz"/corpus_scene/*; do
  run "seed scene $(basename "$f")" "0 1 2" "" warp "$f" in.vdb out.vdb --threads 2
done
for f in "$fuzz"/corpus_vdb/*; do
  bug=""
  case "$(basename "$f")" in
    huge-tile.vdb) continue ;; # 6.9e10 voxels: replayed below, with and without a limit
  esac
  run "seed vdb $(basename "$f")" "0 1 2" "$bug" warp affine.json "$f" out.vdb --threads 2
done
run "seed vdb huge-tile.vdb --max-memory 1G" "1" "" warp affine.json "$fuzz/corpus_vdb/huge-tile.vdb" out.vdb --max-memory 1G
run "seed vdb huge-tile.vdb (this machine's memory)" "1" "" warp affine.json "$fuzz/corpus_vdb/huge-tile.vdb" out.vdb
echo "known bugs (not counted): $known"
echo "$((checks - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
