#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# cpack -G DEB from the build tree's install rules, then: dpkg-deb -I shows the computed Depends,
# dpkg-deb -x unpacks into a temporary root, and the tools run from there (docs/build.md#debian-package).
# The install rules are run by `cmake --install` into a staging folder that cpack packages under
# CPACK_PACKAGING_INSTALL_PREFIX: plain `cpack` would first build the target `all` (its preinstall
# step), which a test must not do.
#   deb_test.sh BUILD_DIR SOURCE_DIR WORK
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd); work=$3
fail() { echo "deb_test: FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/stage" >"$work/install.log"
prefix=$(sed -nE 's/^set\(CPACK_PACKAGING_INSTALL_PREFIX "([^"]+)"\)/\1/p' "$build/CPackConfig.cmake")
[[ -n $prefix ]] || fail "CPackConfig.cmake sets no CPACK_PACKAGING_INSTALL_PREFIX"
(cd "$work" && cpack -G DEB --config "$build/CPackConfig.cmake" -B "$work/out" -D CPACK_INSTALL_CMAKE_PROJECTS= \
   -D "CPACK_INSTALLED_DIRECTORIES=$work/stage;${prefix#/}" >"$work/cpack.log" 2>&1) ||
  { cat "$work/cpack.log"; fail "cpack -G DEB failed"; }
version=$(sed -nE 's/^set\(CPACK_PACKAGE_VERSION "([^"]+)"\)/\1/p' "$build/CPackConfig.cmake")
deb="$work/out/probe_${version}_amd64.deb"
[[ -f $deb ]] || fail "no $deb (found: $(ls "$work/out"))"
info=$(dpkg-deb -I "$deb")
depends=$(sed -nE 's/^ Depends: //p' <<<"$info")
echo "deb_test: Depends: $depends"
# computed from the binaries by dpkg-shlibdeps: the C/C++ runtime and each plugin's library
for lib in libc6 libstdc++6 libopenexr-3-1-30 libtbb12 libopencolorio2.1; do
  grep -q "$lib" <<<"$depends" || fail "Depends lacks $lib: $depends"
done
dpkg-deb -x "$deb" "$work/root"
r="$work/root$prefix"
[[ -x $r/bin/shproject && -f $r/lib/probe/probe_exr.so && -f $r/share/man/man1/shproject.1 ]] ||
  fail "the package lacks the tools, plugins or man pages"
unset PROBE_PLUGIN_PATH
"$r/bin/shproject" "$src/data_samples/sky_sun_latlong.exr" -q -o "$work/sky.json"
"$build/bin/shproject" "$src/data_samples/sky_sun_latlong.exr" -q -o "$work/sky_build.json"
cmp "$work/sky.json" "$work/sky_build.json" || fail "packaged shproject's output differs"
"$r/bin/irradiance" --sh "$work/sky.json" --size 32x16 -q -o "$work/irr.exr"
"$r/bin/shadowbake" "$src/data_samples/ground_box_sun.gltf" -o "$work/sun" --size 32 -q
[[ -f $work/sun.json ]] || fail "packaged shadowbake wrote no JSON"
echo "deb_test: ok ($deb)"
