# Each layer's library sees only the headers of the layers it links (CMakeLists.txt, "one
# library per layer"): a translation unit compiled with a layer's include path can include its
# own headers and those below it, and one that includes a header of a layer above fails.
# usage: test_layers.sh FLAGS_FILE   (lines "LAYER;dir:dir:...", written by CMake)
set -euo pipefail
checks=0 failed=0
compiles() { # compiles DIRS HEADER
  local flags=() d
  IFS=: read -ra dirs <<< "$1"
  for d in "${dirs[@]}"; do flags+=("-I$d"); done
  echo "#include \"$2\"" | cc -std=c11 -D_POSIX_C_SOURCE=200809L -fsyntax-only "${flags[@]}" -x c - 2>/dev/null
}
expect() { # expect LAYER yes|no HEADER
  local dirs; dirs=$(sed -n "s/^$1;//p" "$flags_file")
  checks=$((checks + 1))
  if compiles "$dirs" "$3"; then got=yes; else got=no; fi
  if [ "$got" = "$2" ]; then echo "ok: $1 includes $3: $got"
  else echo "FAIL: $1 includes $3: $got, expected $2"; failed=$((failed + 1)); fi
}
flags_file="$1"
expect core yes core/framework.h
expect core no warps/warps.h
expect core no scene/scene.h
expect core no vw_volume.h
expect warps yes warps/warps.h
expect warps no scene/scene.h
expect warps no engine/warp.h
expect scene yes scene/scene.h
expect scene no engine/warp.h
expect scene no vw_volume.h
expect engine yes engine/warp.h
expect engine no sequence/morph.h
expect engine no preview/preview.h
expect engine no lib/pipeline.h
expect sequence yes sequence/morph.h
expect sequence no preview/preview.h
expect sequence no lib/pipeline.h
expect preview yes preview/preview.h
expect preview no sequence/morph.h
expect preview no lib/pipeline.h
expect lib yes lib/pipeline.h
expect lib no cli/cli.h
echo "$((checks - failed)) passed, $failed failed"
[ "$failed" -eq 0 ]
