#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Makes the README/docs pictures from data_samples/ with the built tools:
#   docs/images/view_sun.png    the sample scene lit by the sample sky: the residual SH of
#                               shproject --extract-sun and the extracted sun with its shadow map
#   docs/images/view_spot.png   the same scene lit by a spot light, PCF 5x5
#   docs/images/view_point.png  the same scene lit by a point light (cube shadow map)
#   docs/images/sheet_sky.png   sheet: sky with sun, SH vs exact irradiance, relative error
#   docs/images/sheet_sky_sun.png  sheet of the sky's residual SH and extracted sun: SH alone, SH + sun,
#                               exact, and both errors
#   docs/images/sheet_studio.png
#   docs/images/specular_sky.png  split-sum IBL spheres (roughness x metallic) from specular's KTX2
#                               cube and ggx table of the sample sky, diffuse from its SH
#   docs/images/sun_spiaggia.png  the scene under a real sunny map: its SH alone | the residual's SH
#                                 + the extracted sun and its shadow map (needs the shared data)
# Usage: scripts/make_pictures.sh [BUILD_DIR]   (default build/release; needs probeview built)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build/release}
bin=$build/bin
samples=$here/data_samples
out=$here/docs/images
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT INT TERM
mkdir -p "$out"
export LP_NUM_THREADS=2

for t in shproject irradiance shadowbake probeview specular; do
  [ -x "$bin/$t" ] || { echo "make_pictures.sh: $bin/$t not built" >&2; exit 3; }
done

"$bin/shproject" "$samples/sky_sun_latlong.exr" -o "$tmp/sky.json"
"$bin/shproject" "$samples/studio_latlong.exr" -o "$tmp/studio.json"
"$bin/irradiance" "$samples/sky_sun_latlong.exr" --method exact --size 128x64 -q -o "$tmp/sky_exact.exr"
"$bin/irradiance" "$samples/studio_latlong.exr" --method exact --size 128x64 -q -o "$tmp/studio_exact.exr"

"$bin/probeview" --sheet "$samples/sky_sun_latlong.exr" --sh "$tmp/sky.json" --exact "$tmp/sky_exact.exr" -q \
  -o "$out/sheet_sky.png"
"$bin/probeview" --sheet "$samples/studio_latlong.exr" --sh "$tmp/studio.json" --exact "$tmp/studio_exact.exr" -q \
  -o "$out/sheet_studio.png"

"$bin/specular" "$samples/sky_sun_latlong.exr" -q -o "$tmp/sky.ktx2" >/dev/null
"$bin/specular" --lut "$tmp/lut.exr" -q >/dev/null
"$bin/probeview" --specular "$tmp/sky.ktx2" --lut "$tmp/lut.exr" --sh "$tmp/sky.json" --panel 160 -q \
  -o "$out/specular_sky.png"

for light in spot point; do
  "$bin/shadowbake" "$samples/ground_box_$light.gltf" -o "$tmp/$light" --size 2048 -q
done
# the sky's sun once: out of the SH (the residual's coefficients) and into the shadow-casting light
"$bin/shproject" "$samples/sky_sun_latlong.exr" --extract-sun -q -o "$tmp/sky_residual.json"
"$bin/probeview" --sheet "$samples/sky_sun_latlong.exr" --sh "$tmp/sky_residual.json" --exact "$tmp/sky_exact.exr" -q \
  -o "$out/sheet_sky_sun.png"
"$bin/shadowbake" "$samples/ground_box_sun.gltf" --sun-from "$tmp/sky_residual.json" -o "$tmp/sun" --size 2048 -q
"$bin/probeview" "$samples/ground_box_sun.gltf" --sh "$tmp/sky_residual.json" --shadows "$tmp/sun.json" --filter pcf3 \
  --camera auto --view-from -1,1.1,0.6 --size 960x540 --ev -2.5 -o "$out/view_sun.png"
"$bin/probeview" "$samples/ground_box_spot.gltf" --sh "$tmp/studio.json" --shadows "$tmp/spot.json" --filter pcf5 \
  --camera auto --view-from 1,1.1,0.8 --size 960x540 --ev -1 -o "$out/view_spot.png"
"$bin/probeview" "$samples/ground_box_point.gltf" --sh "$tmp/studio.json" --shadows "$tmp/point.json" --filter poisson \
  --camera auto --view-from 1,1.1,0.8 --size 960x540 --ev -1 -o "$out/view_point.png"
# docs/sun.md: SH alone against residual SH + sun + shadow (no_lights.gltf is the same scene
# without its own light, so that the left picture is lit by the SH alone).
spiaggia=${PROBE_SHARED_DATA_DIR:-$here/../shared/data}/envmaps/polyhaven-bevy/spiaggia_di_mondello_1k.hdr
if [ -f "$spiaggia" ]; then
  "$bin/shproject" "$spiaggia" -q -o "$tmp/sp_full.json"
  "$bin/shproject" "$spiaggia" --extract-sun -q -o "$tmp/sp_sun.json"
  "$bin/shadowbake" "$samples/ground_box_sun.gltf" --sun-from "$tmp/sp_sun.json" -o "$tmp/sp" --size 2048 -q
  "$bin/probeview" "$samples/no_lights.gltf" --sh "$tmp/sp_full.json" --camera auto --view-from -1,1.1,0.6 \
    --size 480x270 --ev -1.5 -q -o "$tmp/sp_a.png"
  "$bin/probeview" "$samples/ground_box_sun.gltf" --sh "$tmp/sp_sun.json" --shadows "$tmp/sp.json" --filter pcf3 \
    --camera auto --view-from -1,1.1,0.6 --size 480x270 --ev -1.5 -q -o "$tmp/sp_b.png"
  oiiotool "$tmp/sp_a.png" "$tmp/sp_b.png" --mosaic 2x1 -o "$out/sun_spiaggia.png"
fi
echo "make_pictures.sh: wrote $(ls "$out" | tr '\n' ' ')"
