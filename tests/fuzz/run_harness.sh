# run_harness.sh FUZZER DIR: every file of DIR once through the libFuzzer binary (no fuzzing).
set -euo pipefail
shopt -s nullglob
files=("$2"/*)
[ ${#files[@]} -gt 0 ] || { echo "no inputs in $2"; exit 0; }
exec "$1" -runs=1 "${files[@]}"
