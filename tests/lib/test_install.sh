# Installs voxwarp into a temporary prefix (cmake --install), then, against that prefix only:
# builds docs/library.md's example through pkg-config and through find_package(voxwarp), runs
# both on a volume and checks their outputs equal `voxwarp warp` with the same scene; imports
# the Python module from PREFIX/lib/python3/dist-packages and warps a file with it.
# usage: test_install.sh (environment: VW_BUILD, VW_SRC, VW_SCRATCH, VW_REF, VW_PYTHON)
set -euo pipefail
: "${VW_BUILD:?}" "${VW_SRC:?}" "${VW_SCRATCH:?}" "${VW_REF:?}"
python="${VW_PYTHON:-/usr/bin/python3}"
rm -rf "$VW_SCRATCH" && mkdir -p "$VW_SCRATCH" && cd "$VW_SCRATCH"
checks=0 failed=0
check() { local what="$1"; shift; checks=$((checks + 1))
  if "$@"; then echo "ok: $what"; else echo "FAIL: $what"; failed=$((failed + 1)); fi; }

prefix="$PWD/prefix"
cmake --install "$VW_BUILD" --prefix "$prefix" > install.log
libdir=$(dirname "$(find "$prefix" -name 'libvoxwarp.so' | head -1)")
check "installed: library, header, pkg-config file, CMake package, module, command" \
  test -e "$libdir/libvoxwarp.so" -a -e "$prefix/include/voxwarp.h" \
       -a -e "$libdir/pkgconfig/voxwarp.pc" -a -e "$libdir/cmake/voxwarp/voxwarpConfig.cmake" \
       -a -e "$prefix/lib/python3/dist-packages/voxwarp/__init__.py" -a -x "$prefix/bin/voxwarp"

# the example in docs/library.md is examples/warp_example.c, verbatim
sed -n '/<!-- example: examples\/warp_example.c -->/,/^```$/p' "$VW_SRC/docs/library.md" |
  sed '1,2d;$d' > example_from_docs.c
check "docs/library.md shows examples/warp_example.c verbatim" \
  cmp -s example_from_docs.c "$VW_SRC/examples/warp_example.c"
cp "$VW_SRC/examples/warp_example.c" example.c

# through pkg-config (the prefix is found from the .pc file's own place)
export PKG_CONFIG_PATH="$libdir/pkgconfig"
check "pkg-config --modversion = voxwarp --version" \
  test "voxwarp $(pkg-config --modversion voxwarp)" = "$("$prefix/bin/voxwarp" --version)"
cc -std=c11 -Wall -Wextra -Werror example.c $(pkg-config --cflags --libs voxwarp) \
  -Wl,-rpath,"$(pkg-config --variable=libdir voxwarp)" -o example_pc
# through find_package
mkdir -p cm && cat > cm/CMakeLists.txt <<'CMAKE'
cmake_minimum_required(VERSION 3.18)
project(voxwarp_example C)
find_package(voxwarp 0.1 REQUIRED)
add_executable(example ../example.c)
target_link_libraries(example PRIVATE voxwarp::voxwarp)
CMAKE
cmake -S cm -B cm/build -DCMAKE_PREFIX_PATH="$prefix" > cm.log
cmake --build cm/build > cm-build.log
links_prefix() { # the libvoxwarp.so.0 the dynamic linker picks for $1 is the prefix's
  local found; found=$(ldd "$1" | sed -n 's/.*libvoxwarp.so.0 => \([^ ]*\) .*/\1/p')
  [ -n "$found" ] && [ "$(realpath "$found")" = "$(realpath "$libdir/libvoxwarp.so.0")" ]
}
check "the example links libvoxwarp.so.0 from the prefix (pkg-config)" links_prefix example_pc
check "the example links libvoxwarp.so.0 from the prefix (find_package)" links_prefix cm/build/example

"$VW_REF" make fog-sphere in.vdb --radius 1.0 --voxel 0.05
# the example's built-in scene, as a file for the command
echo '{"voxwarp": 1, "warps": [{"type": "affine", "matrix": [[1, 0.25, 0, 0.5], [0, 1, 0, 0], [0, 0, 1, 0]]}]}' > scene.json
check "the example's scene is that one" grep -q '\[\[1, 0.25, 0, 0.5\], \[0, 1, 0, 0\], \[0, 0, 1, 0\]\]' example.c
"$prefix/bin/voxwarp" warp scene.json in.vdb cli.vdb --quiet
./example_pc in.vdb out_pc.vdb > out_pc.txt
cm/build/example in.vdb out_cm.vdb > out_cm.txt
check "example (pkg-config) = voxwarp warp" "$VW_REF" compare out_pc.vdb cli.vdb --tol 0
check "example (find_package) = voxwarp warp" "$VW_REF" compare out_cm.vdb cli.vdb --tol 0
check "the example prints the statistics" grep -q '"mapping_evaluations"' out_pc.txt
check "a bad input: the example exits 1 with the one line" \
  sh -c "! ./example_pc nothere.vdb x.vdb 2> err.txt; [ \$(wc -l < err.txt) -eq 1 ] && grep -q '^voxwarp: nothere.vdb: ' err.txt"

# Python from the prefix alone (no LD_LIBRARY_PATH, no build tree)
env -u VOXWARP_LIBRARY PYTHONPATH="$prefix/lib/python3/dist-packages" "$python" - > py.txt <<'PY'
import voxwarp
print(voxwarp.__version__)
stats = voxwarp.warp("scene.json", "in.vdb", "py.vdb")
print(stats["voxels_active_out"], voxwarp.__file__)
PY
check "python: module from the prefix, version = voxwarp --version" \
  test "voxwarp $(head -1 py.txt)" = "$("$prefix/bin/voxwarp" --version)"
check "python: imported from the prefix" grep -q "$prefix/lib/python3/dist-packages/voxwarp" py.txt
check "python warp = voxwarp warp" "$VW_REF" compare py.vdb cli.vdb --tol 0
echo "$((checks - failed)) passed, $failed failed"
[ $failed -eq 0 ]
