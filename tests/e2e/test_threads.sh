# --threads N bounds every thread that works, not only voxwarp's own workers: OpenVDB's
# and NanoVDB's loops (the NanoVDB conversion on reading, the level-set finish, writing)
# run on TBB's pool, which would otherwise start a worker per core. A farm slot of one
# core asks for --threads 1 and must get one busy thread.
#
# Measured from /proc: the threads of the process that do work (more than 30 ms of CPU
# each, /proc/PID/task/TID/stat) while it warps a level set with a non-rigid warp, so the
# band is finished with OpenVDB's tools. Idle threads do not count (OpenVDB's logging
# library starts a few that only wait).
source "$(dirname "$0")/lib.sh"
"$VW_REF" make levelset-sphere sphere.vdb --radius 1 --voxel 0.02
affine_scene stretch.json "[[1.3,0,0,0.01],[0,0.8,0,0],[0,0,1,0]]"

# busy_threads THREADS FINISH [SHARE]: prints how many threads of one warp used > 30 ms of
# CPU and, with SHARE, more than 1/SHARE of the busiest thread's. The one-thread check asks
# for a twentieth: under ASan (every run 2-3x slower) a short-lived thread near the end of
# the run, of 40-60 ms against the main thread's 4.5 s, crossed the plain 30 ms line in 2 of
# 5 runs on a loaded machine; it is not the work a farm slot's limit is about.
busy_threads() {
  "$VOXWARP" warp stretch.json sphere.vdb out.vdb --threads "$1" --levelset-finish "$2" \
    --quiet &
  local pid=$! tick
  tick=$(getconf CLK_TCK)
  declare -A cpu=()
  while kill -0 $pid 2>/dev/null; do
    for stat in /proc/$pid/task/*/stat; do
      # fields after the command name: state is 3rd, utime 14th, stime 15th
      read -r tid used < <(sed 's/^\([0-9]*\) (.*) /\1 /' "$stat" 2>/dev/null |
        awk '{print $1, $13 + $14}') || continue
      [ -n "${used:-}" ] && [ "$used" -gt "${cpu[$tid]:-0}" ] && cpu[$tid]=$used
    done
    sleep 0.01
  done
  wait $pid
  local busy=0 t most=0 share=${3:-0}
  for t in "${!cpu[@]}"; do
    if [ "${cpu[$t]}" -gt "$most" ]; then most=${cpu[$t]}; fi
  done
  for t in "${!cpu[@]}"; do
    if [ $((cpu[$t] * 1000 / tick)) -gt 30 ] && [ $((cpu[$t] * share)) -ge $((most * (share > 0))) ]; then
      busy=$((busy + 1))
    fi
  done
  echo "$busy"
}
for finish in renormalize rebuild; do
  n1=$(busy_threads 1 "$finish" 20)
  check "--threads 1, --levelset-finish $finish: one busy thread (saw $n1)" test "$n1" -eq 1
  if [ "$(nproc)" -ge 2 ]; then
    # the measurement does see a second busy thread when there is one
    n2=$(busy_threads 2 "$finish")
    check "--threads 2, --levelset-finish $finish: two busy threads are seen (saw $n2)" \
      test "$n2" -ge 2
  fi
done
finish
