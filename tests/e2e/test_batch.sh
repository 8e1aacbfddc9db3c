# voxwarp batch: a 6-frame sequence warped by a keyframed translation; every output equals a
# single `voxwarp warp --frame F`; step ranges; two shards (and a Slurm array task) take every
# frame exactly once; --resume leaves finished frames alone; a corrupt frame fails alone.
source "$(dirname "$0")/lib.sh"

for f in 1 2 3 4 5 6; do
  "$VW_REF" make fog-sphere "in_000$f.vdb" --radius 1 --voxel 0.05 --center "0.0$f,0,0"
done
# x moves by 0 at frame 1 up to 0.5 at frame 6; y by a smooth key
cat > move.json <<'EOF'
{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [
  [1, 0, 0, {"keys": [[1, 0], [6, 0.5]]}],
  [0, 1, 0, {"keys": [[1, 0], [6, -0.2]], "interp": "smooth"}],
  [0, 0, 1, 0]]}]}
EOF
mkdir -p all
"$VOXWARP" batch move.json 'in_####.vdb' 'all/out_%04d.vdb' --frames 1-6 --quiet
check "batch writes six frames" test "$(ls all | wc -l)" -eq 6
for f in 1 2 3 4 5 6; do
  "$VOXWARP" warp move.json "in_000$f.vdb" "single_$f.vdb" --frame "$f" --quiet
  check "frame $f equals voxwarp warp --frame $f" "$VW_REF" compare "all/out_000$f.vdb" "single_$f.vdb" --tol 0
done
# the keyframes do move the volume: frame 4 differs from frame 4's input
if "$VW_REF" compare all/out_0004.vdb in_0004.vdb --tol 1e-3 >/dev/null; then
  bad "keyframed translation moved nothing at frame 4"
else
  ok "keyframed translation moves frame 4"
fi

# the other token forms name the same files
mkdir -p houdini
"$VOXWARP" batch move.json 'in_$F4.vdb' 'houdini/out.$F4.vdb' --frames 2 --quiet
check "\$F4 patterns" "$VW_REF" compare houdini/out.0002.vdb all/out_0002.vdb --tol 0

# step ranges: 1, 3, 5 only
mkdir -p step
"$VOXWARP" batch move.json 'in_####.vdb' 'step/o_####.vdb' --frames 1-6:2 --quiet
check "--frames 1-6:2 writes frames 1, 3, 5" test "$(ls step | tr '\n' ' ')" = "o_0001.vdb o_0003.vdb o_0005.vdb "

# two shards together: every frame exactly once
mkdir -p s1 s2
"$VOXWARP" batch move.json 'in_####.vdb' 's1/o_####.vdb' --frames 1-6 --shard 1/2 2>s1.txt
"$VOXWARP" batch move.json 'in_####.vdb' 's2/o_####.vdb' --frames 1-6 --shard 2/2 2>s2.txt
check "shard 1/2 takes 1, 3, 5" test "$(ls s1 | tr '\n' ' ')" = "o_0001.vdb o_0003.vdb o_0005.vdb "
check "shard 2/2 takes 2, 4, 6" test "$(ls s2 | tr '\n' ' ')" = "o_0002.vdb o_0004.vdb o_0006.vdb "
check "shards together: each frame once" test "$( (ls s1; ls s2) | sort | uniq -c | awk '$1 != 1' | wc -l)" -eq 0
check "shard note says which share" grep -q "shard 2/2 (--shard 2/2): 3 of 6 frames, 2 to 6 every 2" s2.txt
for f in 2 4 6; do
  check "shard frame $f equals the full run" "$VW_REF" compare "s2/o_000$f.vdb" "all/out_000$f.vdb" --tol 0
done
# a Slurm array task (--array=1-3): task 2 takes positions 1 and 4, frames 2 and 5
mkdir -p slurm
SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_MIN=1 SLURM_ARRAY_TASK_MAX=3 SLURM_ARRAY_TASK_COUNT=3 \
  "$VOXWARP" batch move.json 'in_####.vdb' 'slurm/o_####.vdb' --frames 1-6 2>slurm.txt
check "Slurm task 2 of 3 takes frames 2 and 5" test "$(ls slurm | tr '\n' ' ')" = "o_0002.vdb o_0005.vdb "
check "Slurm note names the task" grep -q "shard 2/3 (SLURM_ARRAY_TASK_ID=2 of 1..3)" slurm.txt
# --shard beats the environment
mkdir -p both
SLURM_ARRAY_TASK_ID=2 SLURM_ARRAY_TASK_COUNT=3 \
  "$VOXWARP" batch move.json 'in_####.vdb' 'both/o_####.vdb' --frames 1-6 --shard 1/1 --quiet
check "--shard overrides the Slurm variables" test "$(ls both | wc -l)" -eq 6
# a Slurm list array does not map to shares: a clear usage error
expect_error "Slurm list array" 2 "does not map" "" env SLURM_ARRAY_TASK_ID=5 SLURM_ARRAY_TASK_MIN=1 \
  SLURM_ARRAY_TASK_MAX=9 SLURM_ARRAY_TASK_COUNT=3 "$VOXWARP" batch move.json 'in_####.vdb' 'x_####.vdb' --frames 1-6

# --resume: finished frames are not touched, a missing one is made
stamp() { for f in 1 2 3 4 5 6; do stat -c '%n %y' "all/out_000$f.vdb" 2>/dev/null || true; done; }
rm all/out_0004.vdb
before=$(stamp)
sleep 1.1
"$VOXWARP" batch move.json 'in_####.vdb' 'all/out_%04d.vdb' --frames 1-6 --resume 2>resume.txt
after=$(stamp)
check "--resume remade the missing frame 4" test -f all/out_0004.vdb
check "--resume left frames 1-3, 5, 6 untouched (mtimes)" test "$(echo "$before")" = "$(echo "$after" | grep -v out_0004)"
check "--resume frame 4 equals the single warp" "$VW_REF" compare all/out_0004.vdb single_4.vdb --tol 0
check "--resume says what it skipped" grep -q "1 frames written, 5 already there" resume.txt
# a truncated output is not complete: --resume warps it again
head -c 100 all/out_0002.vdb > trunc && mv trunc all/out_0002.vdb
"$VOXWARP" batch move.json 'in_####.vdb' 'all/out_%04d.vdb' --frames 1-6 --resume 2>resume2.txt
check "--resume redoes an unreadable output" "$VW_REF" compare all/out_0002.vdb single_2.vdb --tol 0
check "--resume says why it redid frame 2" grep -q "frame 2: all/out_0002.vdb does not read" resume2.txt

# a corrupt frame in the middle fails alone
echo "not a volume" > in_0003.vdb
mkdir -p bad
rc=0
"$VOXWARP" batch move.json 'in_####.vdb' 'bad/o_####.vdb' --frames 1-6 --quiet 2>bad.txt || rc=$?
cat bad.txt
check "a failed frame makes the exit status 1" test "$rc" -eq 1
check "the other five frames are written" test "$(ls bad | tr '\n' ' ')" = "o_0001.vdb o_0002.vdb o_0004.vdb o_0005.vdb o_0006.vdb "
check "the summary names frame 3 and why" grep -q '^voxwarp: 1 of 6 frames failed: 3 (in_0003.vdb: ' bad.txt
check "one failure is said once (in the summary)" test "$(grep -c in_0003.vdb bad.txt)" -eq 1
check "no temporary files are left" test "$(ls -a bad | grep -c vwtmp)" -eq 0
for f in 1 5; do
  check "frame $f still right" "$VW_REF" compare "bad/o_000$f.vdb" "all/out_000$f.vdb" --tol 0
done

# one input warped at every frame (no token in IN_PATTERN)
mkdir -p one
"$VOXWARP" batch move.json in_0001.vdb 'one/o_##.vdb' --frames 5-6 --quiet
"$VOXWARP" warp move.json in_0001.vdb one_6.vdb --frame 6 --quiet
check "a plain IN is warped at each frame" "$VW_REF" compare one/o_06.vdb one_6.vdb --tol 0

# per-frame statistics
mkdir -p st
"$VOXWARP" batch move.json 'in_####.vdb' 'st/o_####.vdb' --frames 1-2 --stats 'st/stats_####.json' --quiet
check "--stats PATTERN writes one file per frame" python3 -c "import json; [json.load(open('st/stats_000%d.json' % f))['voxels_active_out'] for f in (1, 2)]"

# Ctrl-C: the frame in progress is dropped whole, no other frame starts, exit 1
"$VW_REF" make fog-sphere big.vdb --radius 1 --voxel 0.02
mkdir -p intr
"$VOXWARP" batch move.json big.vdb 'intr/o_####.vdb' --frames 1-60 --exact --threads 1 --quiet 2>intr.txt &
pid=$!
for _ in $(seq 1 400); do [ -e intr/o_0003.vdb ] && break; sleep 0.05; done
kill -INT "$pid" 2>/dev/null || true
rc=0
wait "$pid" || rc=$?
cat intr.txt
check "SIGINT: exit status 1" test "$rc" -eq 1
check "SIGINT: says where it stopped" grep -q "^voxwarp: interrupted at frame [0-9]*: [0-9]* of 60 frames written" intr.txt
check "SIGINT: not every frame was written" test "$(ls intr | wc -l)" -lt 60
check "SIGINT: no temporary files" test "$(ls -a intr | grep -c vwtmp)" -eq 0
last=$(ls intr | tail -1)
n=${last#o_}; n=$((10#${n%.vdb}))
"$VOXWARP" warp move.json big.vdb intr_ref.vdb --frame "$n" --exact --quiet
check "SIGINT: the last frame written ($n) is whole" "$VW_REF" compare "intr/$last" intr_ref.vdb --tol 0

# usage errors
expect_error "--frames is required" 2 "--frames A-B" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u_####.vdb'
expect_error "last before first" 2 "before the first" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u_####.vdb' --frames 6-1
expect_error "step 0" 2 "step must be > 0" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u_####.vdb' --frames 1-6:0
expect_error "two tokens" 2 "more than one frame token" "" "$VOXWARP" batch move.json 'in_####_%04d.vdb' 'u_####.vdb' --frames 1-2
expect_error "OUT without a token" 2 "has no frame token" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u.vdb' --frames 1-2
expect_error "bad shard" 2 "K must be in 1..N" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u_####.vdb' --frames 1-2 --shard 3/2
expect_error "--frame is not for batch" 2 "--frame does not apply" "" "$VOXWARP" batch move.json 'in_####.vdb' 'u_####.vdb' --frames 1-2 --frame 3
echo '{"voxwarp": 1, "warps": [' > broken.json
expect_error "a broken scene is said once" 2 "broken.json: line" "" "$VOXWARP" batch broken.json 'in_####.vdb' 'u_####.vdb' --frames 1-6
check "no output of the usage errors" test "$(ls u_* 2>/dev/null | wc -l)" -eq 0
finish
