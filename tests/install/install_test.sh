#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# cmake --install into a temporary prefix, then move the prefix and run every installed tool on
# data_samples/ (docs/build.md#install). Leaves the moved prefix in WORK/prefix for the consumer
# tests (ctest fixture probe_install).
#   install_test.sh BUILD_DIR SOURCE_DIR WORK
set -euo pipefail
build=$(cd "$1" && pwd); src=$(cd "$2" && pwd); work=$3
fail() { echo "install_test: FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work"
cmake --install "$build" --prefix "$work/staged" >"$work/install.log"

cd "$work/staged"
for f in bin/shproject bin/irradiance bin/shadowbake bin/specular bin/probediff lib/libprobe.a include/probe/sh.h include/probe/shadow_bake.h \
         lib/probe/probe_exr.so lib/probe/probe_ocio.so lib/probe/probe_tbb.so lib/probe/probe_oiio.so \
         lib/cmake/probe/probeConfig.cmake lib/cmake/probe/probeConfigVersion.cmake lib/cmake/probe/probeTargets.cmake \
         lib/cmake/probe/probeToolTargets.cmake lib/cmake/probe/ProbeAssets.cmake lib/pkgconfig/probe.pc \
         share/man/man1/shproject.1 share/man/man1/irradiance.1 share/man/man1/shadowbake.1 share/man/man1/specular.1 \
         share/man/man1/probediff.1 \
         share/bash-completion/completions/shproject share/bash-completion/completions/irradiance \
         share/bash-completion/completions/shadowbake share/bash-completion/completions/specular \
         share/bash-completion/completions/probediff \
         share/probe/shaders/sh_irradiance.glsl \
         share/doc/probe/README.md share/doc/probe/build.md; do
  [[ -e $f ]] || fail "cmake --install did not install $f"
done
if [[ -e "$build/bin/probeview" ]]; then
  for f in bin/probeview share/man/man1/probeview.1 share/bash-completion/completions/probeview; do
    [[ -e $f ]] || fail "cmake --install did not install $f"
  done
fi
# no absolute build or source path in what was installed as a binary
for dir in "$build" "$src"; do
  if grep -rlF "$dir" bin lib/probe lib/libprobe.a; then fail "installed binaries above contain $dir"; fi
done

mv "$work/staged" "$work/prefix"
cd "$work"
p="$work/prefix/bin"
s="$src/data_samples"
export -n PROBE_PLUGIN_PATH 2>/dev/null || true
unset PROBE_PLUGIN_PATH
# shproject (EXR through probe_exr) and the build tree's shproject agree byte for byte
"$p/shproject" "$s/sky_sun_latlong.exr" -q -o sky.json
"$build/bin/shproject" "$s/sky_sun_latlong.exr" -q -o sky_build.json
cmp sky.json sky_build.json || fail "moved shproject's JSON differs from the build tree's"
"$p/shproject" "$s/sky_sun_latlong.hdr" -q -o sky_hdr.json
"$p/irradiance" "$s/sky_sun_latlong.exr" --size 32x16 -q -o irr.exr
"$p/irradiance" --compare irr.exr irr.exr --report report.json -q >/dev/null
"$p/shadowbake" "$s/ground_box_point.gltf" -o point --size 32 -q
[[ $(ls point_*.exr | wc -l) -eq 6 ]] || fail "shadowbake wrote $(ls point_*.exr | wc -l) faces, not 6"
"$p/specular" "$s/sky_sun_latlong.exr" --size 16 --levels 2 -q -o spec.ktx2 >spec.json
[[ -s spec.ktx2 ]] || fail "moved specular wrote no KTX2"
"$p/specular" --lut lut.exr --lut-size 8 -q >/dev/null
"$p/probediff" sky.json sky_build.json -q >/dev/null || fail "moved probediff: the same JSON differs"
if [[ -x $p/probeview ]]; then
  "$p/probeview" --sheet "$s/sky_sun_latlong.exr" --sh sky.json -q -o sheet.png
  [[ -s sheet.png ]] || fail "probeview wrote no sheet"
fi
# pkg-config from the moved prefix: compile and run the consumer's program
flags=$(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs probe)
[[ $flags == *"$work/prefix/lib/pkgconfig/../../include"* ]] || fail "probe.pc does not follow the moved prefix: $flags"
# shellcheck disable=SC2086
c++ -std=c++20 -O0 "$src/tests/consumer/main.cpp" -o pc_consumer $flags
./pc_consumer "$s/ground_box_sun.gltf" | grep -q "^Y00 0.282094792 triangles" || fail "pkg-config consumer"
echo "install_test: ok"
