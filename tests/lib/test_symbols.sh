# libvoxwarp exports exactly the functions voxwarp.h declares VOXWARP_API, and has a SONAME
# of the form libvoxwarp.so.MAJOR.
# usage: test_symbols.sh LIBRARY HEADER MAJOR
set -euo pipefail
lib="$1" header="$2" major="$3"
failed=0
exported=$(nm -D --defined-only "$lib" | awk '$2 ~ /^[TDBRVW]$/ {print $3}' | sed 's/@.*//' |
           grep -v '^VOXWARP_0$' | sort -u)
declared=$(grep -v '^#' "$header" | tr '\n' ' ' | grep -o 'VOXWARP_API[^;(]*(' |
           sed 's/.*[ *]\(voxwarp_[a-z_0-9]*\)[ ]*(/\1/' | sort -u)
others=$(comm -23 <(echo "$exported") <(echo "$declared"))
missing=$(comm -13 <(echo "$exported") <(echo "$declared"))
if [ -n "$others" ]; then echo "FAIL: exported but not public: $(echo $others | head -c 400)"; failed=1; fi
if [ -n "$missing" ]; then echo "FAIL: declared but not exported: $missing"; failed=1; fi
n=$(echo "$declared" | wc -l)
soname=$(readelf -d "$lib" | sed -n 's/.*Library soname: \[\(.*\)\]/\1/p')
if [ "$soname" != "libvoxwarp.so.$major" ]; then echo "FAIL: SONAME '$soname'"; failed=1; fi
[ $failed -eq 0 ] && echo "ok: $n public functions exported, nothing else; SONAME $soname"
echo "$((2 - failed)) passed, $failed failed"
exit $failed
