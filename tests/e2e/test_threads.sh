# --threads N bounds every thread that works, not only voxwarp's own workers: OpenVDB's
# and NanoVDB's loops (the NanoVDB conversion, the level-set finish, writing)
# run on TBB's pool, which would otherwise start a worker per core. A farm slot of one
# core asks for --threads 1 and must get one busy thread.
#
# Measured from /proc while the process warps a level set with a non-rigid warp, so the
# band is finished with OpenVDB's tools: the CPU time of the whole process (which counts
# threads that have already ended: the engine's workers live for one parallel loop each,
# too briefly to be seen one by one) against that of its main thread. What the other
# threads used is the difference. OpenVDB's logging library starts a few threads that
# only wait; they use nothing.
source "$(dirname "$0")/lib.sh"
# (a band of about 550 000 voxels: at 0.02, 200 000, the renormalizing warp gave the second
# thread 40-50 ms, too close to the line below to tell from noise)
"$VW_REF" make levelset-sphere sphere.vdb --radius 1 --voxel 0.012
affine_scene stretch.json "[[1.3,0,0,0.01],[0,0.8,0,0],[0,0,1,0]]"

# cpu_split THREADS FINISH: prints "MAIN OTHERS", the milliseconds of CPU the main thread
# and all other threads of one warp used (the last values read, every 10 ms, before it
# exited).
cpu_split() {
  "$VOXWARP" warp stretch.json sphere.vdb out.vdb --threads "$1" --levelset-finish "$2" \
    --quiet &
  local pid=$! tick all=0 main=0 a m
  tick=$(getconf CLK_TCK)
  while kill -0 $pid 2>/dev/null; do
    # Both files in one read, microseconds apart, and a pair kept only when both were read:
    # reading them in two commands let the process exit between the two, so the last
    # total was paired with a main thread's time one poll older (30-40 ms of phantom
    # "others" at --threads 1). Fields after the command name: utime is the 12th, stime
    # the 13th.
    read -r a m < <(cat /proc/$pid/stat /proc/$pid/task/$pid/stat 2>/dev/null |
      sed 's/^.*) //' | awk '{t[NR] = $12 + $13} END {if (NR == 2) print t[1], t[2]}') || true
    if [ -n "${m:-}" ] && [ "$a" -ge "$all" ]; then
      all=$a main=$m
    fi
    sleep 0.01
  done
  wait $pid
  local others=$((all > main ? all - main : 0))
  echo "$((main * 1000 / tick)) $((others * 1000 / tick))"
}
for finish in renormalize rebuild; do
  read -r main1 others1 < <(cpu_split 1 "$finish")
  # one busy thread: what the others used stays within a tick or two and a twentieth of
  # the main thread's (under ASan a short-lived thread near the end used 40-60 ms against
  # the main thread's 4.5 s on a loaded machine)
  check "--threads 1, --levelset-finish $finish: one busy thread (main ${main1} ms, others ${others1} ms)" \
    test "$others1" -le $((30 + main1 / 20))
  if [ "$(nproc)" -ge 2 ]; then
    # the measurement does see a second busy thread when there is one
    read -r main2 others2 < <(cpu_split 2 "$finish")
    check "--threads 2, --levelset-finish $finish: other threads work (main ${main2} ms, others ${others2} ms)" \
      test "$others2" -gt $((30 + main2 / 10))
  fi
done
finish
