# Bad input: one clear line naming what is wrong, exit status 1 or 2, no output file, no
# temporary file, and the input untouched.
source "$(dirname "$0")/lib.sh"
"$VW_REF" make fog-sphere in.vdb
cp in.vdb in_copy.vdb
affine_scene ok.json "[[1,0,0,0.05],[0,1,0,0],[0,0,1,0]]"
printf 'this is not a VDB file\n' > text.vdb
head -c 3000 in.vdb > truncated.vdb
head -c 3000 in.vdb > head.bin
printf '{"voxwarp": 1, "warps": [' > broken.json
printf '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1,0,0,0],[0,1,0,"x"],[0,0,1,0]]}]}' > badpath.json

expect_error "missing input" 1 "missing.vdb" out.vdb "$VOXWARP" warp ok.json missing.vdb out.vdb
expect_error "not a VDB" 1 "text.vdb" out.vdb "$VOXWARP" warp ok.json text.vdb out.vdb
expect_error "truncated VDB" 1 "truncated.vdb" out.vdb "$VOXWARP" warp ok.json truncated.vdb out.vdb
expect_error "bad JSON" 2 "broken.json: line 1" out.vdb "$VOXWARP" warp broken.json in.vdb out.vdb
expect_error "bad value names its JSON path" 2 "warps\[0\].matrix\[1\]\[3\]: expected a number" out.vdb "$VOXWARP" warp badpath.json in.vdb out.vdb
expect_error "missing scene" 2 "nope.json: cannot open" out.vdb "$VOXWARP" warp nope.json in.vdb out.vdb
expect_error "output folder missing" 1 "does not exist" nodir/out.vdb "$VOXWARP" warp ok.json in.vdb nodir/out.vdb
mkdir -p ro && chmod 555 ro
if [ "$(id -u)" -ne 0 ]; then
  expect_error "output folder read-only" 1 "not writable" ro/out.vdb "$VOXWARP" warp ok.json in.vdb ro/out.vdb
fi
expect_error "unknown option" 2 "unknown option --frobnicate" out.vdb "$VOXWARP" warp ok.json in.vdb out.vdb --frobnicate
expect_error "bad sampler" 2 "--sampler" out.vdb "$VOXWARP" warp ok.json in.vdb out.vdb --sampler cubic
expect_error "missing arguments" 2 "expected SCENE.json IN.vdb OUT.vdb" "" "$VOXWARP" warp ok.json
expect_error "unknown grid" 2 "no grid named \"smoke\"" out.vdb "$VOXWARP" warp ok.json in.vdb out.vdb --grid smoke
expect_error "unknown command" 2 "unknown command" "" "$VOXWARP" frobnicate
expect_error "output limit" 1 "more than --max-voxels 1000" out.vdb "$VOXWARP" warp ok.json in.vdb out.vdb --max-voxels 1000
# A mutated half-float file (a fuzz finding) whose Blosc block size, read where OpenVDB
# reads it, claims 8.66 GB: refused by the validator before OpenVDB allocates it, also
# under a 2 GB address-space limit (where the allocation used to fail as "out of memory").
alloc8g="$VW_SRC/tests/fuzz/regressions/vdb/half-blosc-alloc-8g.vdb"
claim="half-blosc-alloc-8g.vdb: corrupt VDB file: .* claims 8660386050 bytes, the file has [0-9]* after it"
expect_error "a Blosc block larger than the file" 1 "$claim" out.vdb "$VOXWARP" warp ok.json "$alloc8g" out.vdb
limited() { (ulimit -v 2097152 && exec "$@"); }
if limited "$VOXWARP" --version >/dev/null 2>&1; then
  expect_error "... under ulimit -v 2 GB" 1 "$claim" out.vdb limited "$VOXWARP" warp ok.json "$alloc8g" out.vdb
else # a sanitizer build reserves more address space than that at startup
  echo "skipped: the 2 GB address-space check (this voxwarp does not start under ulimit -v)"
fi
# The same file with a second "is_saved_as_half_float" entry of the unregistered type "__de"
# (a later fuzz finding): OpenVDB's readMeta drops entries of "__" types, so the flag stays
# as the first entry set it, and the validator must walk the values the same way.
temporary="$VW_SRC/tests/fuzz/regressions/vdb/half-flag-temporary-type.vdb"
expect_error "a half-float flag of a temporary metadata type" 1 \
  "half-flag-temporary-type.vdb: corrupt VDB file: .* claims 8660386050 bytes" out.vdb \
  "$VOXWARP" warp ok.json "$temporary" out.vdb
"$VW_REF" make frustum frustum.vdb
expect_error "frustum transform refused" 1 "frustum (non-linear) transform" out.vdb "$VOXWARP" warp ok.json frustum.vdb out.vdb
# bit flips in the middle of the file: never a crash (status 0 or 1), never a partial output
for offset in 400 1200 2500 5000 9000; do
  cp in.vdb flipped.vdb
  printf '\xff\x00\xff\x13' | dd of=flipped.vdb bs=1 seek=$offset conv=notrunc status=none
  rc=0
  "$VOXWARP" warp ok.json flipped.vdb flipped_out.vdb --quiet 2>err.txt || rc=$?
  if [ $rc -eq 0 ] || { [ $rc -eq 1 ] && [ "$(grep -c . err.txt)" -eq 1 ] && [ ! -e flipped_out.vdb ]; }; then
    ok "bit flip at $offset: status $rc $(cat err.txt)"
  else
    bad "bit flip at $offset: status $rc, stderr $(cat err.txt)"
  fi
  rm -f flipped_out.vdb
done
check "the input was never touched" cmp in.vdb in_copy.vdb
# the output may be the input: it is replaced atomically
cp in.vdb same.vdb
check "output = input works" "$VOXWARP" warp ok.json same.vdb same.vdb --quiet
"$VOXWARP" warp ok.json in.vdb expected.vdb --quiet
check "output = input gives the same result" "$VW_REF" compare same.vdb expected.vdb --tol 0
finish
