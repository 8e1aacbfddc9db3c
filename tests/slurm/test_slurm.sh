# A real Slurm (Debian 12's slurm-wlm 22.05 with munge, started here as root on private
# ports and folders, tests/slurm/local_slurm.sh) runs docs/batch-and-farm.md's job script as a
# 4-task array:
#   1. every frame is warped exactly once, by the task the documented share rule names, and
#      equals the single-machine `voxwarp batch` of the same range;
#   2. a task killed mid-run (scancel) leaves whole frames only; rerunning the array (the
#      script has --resume) warps exactly the missing frames and leaves the others untouched.
# The script is taken from the doc as it stands; sbatch's command line overrides the
# directives a 2-core machine cannot meet (--array=1-4, --cpus-per-task=1, --mem, --time).
# Skips (77) unless run as root with slurm-wlm and munge installed.
set -euo pipefail
: "${VOXWARP:?}" "${VW_REF:?}" "${VW_SRC:?}" "${VW_SCRATCH:?}"
for tool in slurmctld slurmd munged sbatch srun scontrol squeue sinfo; do
  command -v $tool > /dev/null || { echo "skip: $tool not installed (apt-get install slurm-wlm munge)"; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "skip: the private Slurm runs as root"; exit 77; }
rm -rf "$VW_SCRATCH" && mkdir -p "$VW_SCRATCH" && cd "$VW_SCRATCH"
source "$VW_SRC/tests/slurm/local_slurm.sh"
trap slurm_stop EXIT
checks=0 failed=0
ok() { checks=$((checks + 1)); echo "ok: $*"; }
bad() { checks=$((checks + 1)); failed=$((failed + 1)); echo "FAIL: $*"; }
check() { local what="$1"; shift; if "$@"; then ok "$what"; else bad "$what"; fi; }
same_file() { # same bytes but the UUID of the OpenVDB header (bytes 22..57)
  cmp -s <(head -c 21 "$1") <(head -c 21 "$2") && cmp -s <(tail -c +58 "$1") <(tail -c +58 "$2")
}

# ---- the job script, from the doc ----
sed -n '/^```bash$/,/^```$/p' "$VW_SRC/docs/batch-and-farm.md" |
  awk '/^```bash$/ {block = ""; next} /^```$/ {if (block ~ /#SBATCH --array/) print block; next}
       {block = block $0 "\n"}' > warp.sh
check "docs/batch-and-farm.md has the job-array script" grep -q '^srun voxwarp batch' warp.sh
frames=$(sed -n 's/.*--frames \([0-9]*-[0-9]*\).*/\1/p' warp.sh)
first=${frames%-*} last=${frames#*-}
count=$((last - first + 1))

# ---- the shot: one small fog ball per frame, a keyframed bend ----
mkdir -p shots/sh010 cache/sh010 warped/sh010 logs stats bin ref
"$VW_REF" make fog-sphere cache/ball.vdb --radius 0.5 --voxel 0.03
for f in $(seq "$first" "$last"); do ln -s ../ball.vdb "cache/sh010/smoke.$(printf %04d "$f").vdb"; done
cat > shots/sh010/bend.json <<JSON
{"voxwarp": 1, "warps": [{"type": "features", "features": [
  {"kind": "segment", "source": {"from": [-0.4, 0, 0], "to": [0, 0, 0]},
   "target": {"from": [-0.4, {"keys": [[$first, 0], [$last, 0.2]]}, 0], "to": [0, 0, 0]}},
  {"kind": "point", "source": {"origin": [0.3, 0, 0]},
   "target": {"origin": [{"keys": [[$first, 0.3], [$last, 0.4]]}, 0.05, 0]}}]}]}
JSON
# `voxwarp` on the job's PATH: the real one, also writing one statistics file per frame it
# warps (named after the array task), which is how the test sees who warped what
cat > bin/voxwarp <<SH
#!/bin/bash
exec "$VOXWARP" "\$@" --stats "$PWD/stats/task\${SLURM_ARRAY_TASK_ID}_####.json"
SH
chmod +x bin/voxwarp
export PATH="$PWD/bin:$PATH"

# ---- one machine: the reference ----
"$VOXWARP" batch shots/sh010/bend.json 'cache/sh010/smoke.$F4.vdb' 'ref/smoke.$F4.vdb' \
  --frames "$frames" --quiet
check "single-machine batch wrote $count frames" test "$(ls ref | wc -l)" -eq "$count"

slurm_start "$PWD/slurm"
submit() { sbatch --parsable --array=1-4 --cpus-per-task=1 --mem=256M --time=10 warp.sh; }
wait_job() { # wait_job ID: until no task of the array is left in the queue (at most 300 s)
  for _ in $(seq 1 1500); do
    [ -z "$(squeue -h -j "$1" 2>/dev/null)" ] && return 0
    sleep 0.2
  done
  echo "job $1 still queued after 300 s" >&2; return 1
}
task_states() { scontrol show job -o "$1" | sed -n 's/.*ArrayTaskId=\([0-9]*\) .*JobState=\([A-Z]*\) .*ExitCode=\([0-9:]*\).*/\1 \2 \3/p' | sort -n; }
frame_of() { basename "$1" .json | sed 's/.*_0*//'; }
task_of() { basename "$1" | sed 's/task\([0-9]*\)_.*/\1/'; }

# ---- 1. the array ----
t0=$SECONDS
job=$(submit)
wait_job "$job"
echo "array $job took $((SECONDS - t0)) s"
states=$(task_states "$job")
check "4 tasks, all COMPLETED with exit 0 ($(echo $states))" \
  test "$(echo "$states" | grep -c ' COMPLETED 0:0$')" -eq 4
written=$(ls stats | wc -l)
dupes=$(ls stats | sed 's/task[0-9]*_//' | sort | uniq -d | wc -l)
check "every frame warped once ($written statistics files, $dupes frames twice)" \
  test "$written" -eq "$count" -a "$dupes" -eq 0
wrong_task=0
for s in stats/*.json; do
  f=$(frame_of "$s"); k=$(task_of "$s")
  [ $(((f - first) % 4 + 1)) -eq "$k" ] || wrong_task=$((wrong_task + 1))
done
check "each frame warped by the task of the documented share rule" test "$wrong_task" -eq 0
differ=0
for f in $(seq "$first" "$last"); do
  n=$(printf %04d "$f")
  same_file "warped/sh010/smoke.$n.vdb" "ref/smoke.$n.vdb" || differ=$((differ + 1))
done
check "every frame equals the single-machine warp ($differ differ)" test "$differ" -eq 0

# ---- 2. a task killed mid-run, then --resume ----
rm -rf warped/sh010/* stats/*
job=$(submit)
victim="" share=$((count / 4))
for _ in $(seq 1 3000); do # poll every 0.01 s for a task that has some but not all frames
  for k in 1 2 3 4; do
    n=$(ls stats | grep -c "^task${k}_" || true)
    if [ "$n" -ge 2 ] && [ "$n" -lt $((share - 2)) ]; then victim=$k; break 2; fi
  done
  sleep 0.01
done
[ -n "$victim" ] && scancel "${job}_$victim"
wait_job "$job"
cancelled() { [ -n "$victim" ] && task_states "$job" | grep -q "^$victim CANCELLED"; }
check "a task was caught mid-run and cancelled (task ${victim:-none}: $(task_states "$job" | tr '\n' ' '))" cancelled
done_frames=$(ls warped/sh010 | grep -c '\.vdb$' || true)
missing=$((count - done_frames))
check "the killed task left frames missing ($missing of $count) and no temporary file" \
  test "$missing" -gt 0 -a "$(ls -a warped/sh010 | grep -c vwtmp || true)" -eq 0
partial=0
for v in warped/sh010/*.vdb; do same_file "$v" "ref/$(basename "$v")" || partial=$((partial + 1)); done
check "every frame that is there is whole and right ($partial are not)" test "$partial" -eq 0
ls warped/sh010 | sort > before.txt
stat -c '%n %i %Y' warped/sh010/*.vdb > inodes_before.txt
rm -f stats/*
job=$(submit)
wait_job "$job"
check "the rerun: 4 tasks COMPLETED" test "$(task_states "$job" | grep -c ' COMPLETED 0:0$')" -eq 4
rewarped=$(ls stats | sed 's/task[0-9]*_//; s/\.json$//' | sort)
expected=$(for f in $(seq "$first" "$last"); do n=$(printf %04d "$f"); grep -qx "smoke.$n.vdb" before.txt || echo "$n"; done | sort)
check "--resume warped exactly the $missing missing frames ($(echo "$rewarped" | grep -c . || true) warped)" \
  test "$rewarped" = "$expected"
check "the frames already there were not rewritten" \
  sh -c "stat -c '%n %i %Y' $(sed 's|^|warped/sh010/|' before.txt | tr '\n' ' ') | cmp -s - inodes_before.txt"
differ=0
for f in $(seq "$first" "$last"); do
  n=$(printf %04d "$f")
  same_file "warped/sh010/smoke.$n.vdb" "ref/smoke.$n.vdb" || differ=$((differ + 1))
done
check "after --resume every frame equals the single-machine warp ($differ differ)" test "$differ" -eq 0
echo "$((checks - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
