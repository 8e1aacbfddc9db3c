# run_harness.sh FUZZER DIR: every file of DIR once through the libFuzzer binary (no fuzzing),
# except the inputs regressions/known.txt lists (open bugs, docs/reliability.md "Open bugs"),
# which are named and skipped.
set -euo pipefail
shopt -s nullglob
known="$(dirname "$0")/regressions/known.txt"
files=()
for f in "$2"/*; do
  name="$(basename "$2")/$(basename "$f")"
  if grep -q "^$name " "$known" 2>/dev/null; then
    echo "KNOWN BUG (skipped): $name: $(grep "^$name " "$known" | awk '{print $2}')"
  else
    files+=("$f")
  fi
done
[ ${#files[@]} -gt 0 ] || { echo "no inputs in $2"; exit 0; }
exec "$1" -runs=1 "${files[@]}"
