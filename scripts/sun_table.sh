#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Produces the error table of docs/sun.md#error-table: for every environment map, the relative L2
# error (luminance, docs/conventions.md#errors-where-values-reach-zero) against `irradiance --method
# exact` of order-2 SH alone and of the residual's SH plus the extracted sun as a disc, and the sun
# that was found (or why none was).
# Usage: scripts/sun_table.sh [BIN_DIR] > table.md
# Maps: data_samples/, ../shared/data/envmaps (PROBE_SHARED_DATA_DIR) and Debian's blender-data
# studio HDRIs (/usr/share/blender/datafiles/studiolights/world); absent sets are skipped. Output
# maps: 128x64 gltf lat-long, --window none.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build/bin}
data=${PROBE_SHARED_DATA_DIR:-$here/../shared/data}/envmaps
blender=/usr/share/blender/datafiles/studiolights/world
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

maps=""
for f in "$here"/data_samples/*.exr "$here"/data_samples/*.hdr "$data"/*/*.exr "$data"/*/*.hdr "$data"/*/*.dds \
         "$blender"/*.exr; do
    [ -f "$f" ] && maps="$maps $f"
done

label() { echo "$1" | sed -e "s|$data/|shared/|" -e "s|$here/||" -e "s|$blender/|blender-data/|"; }
l2() { python3 -c "import json,sys; print('%.3e' % json.load(open(sys.argv[1]))['errors']['luminance']['rel_l2'])" "$1"; }

echo "| map | sun | share | radius | SH alone rel L2 | SH + sun rel L2 | ratio |"
echo "|---|---|---|---|---|---|---|"
for f in $maps; do
    if ! "$bin/irradiance" "$f" --compare --report "$tmp/a.json" -q >/dev/null 2>"$tmp/err" ||
       ! "$bin/irradiance" "$f" --compare --extract-sun --report "$tmp/b.json" -q >/dev/null 2>"$tmp/err" ||
       ! "$bin/shproject" "$f" --extract-sun -o "$tmp/sh.json" -q 2>"$tmp/err"; then
        echo "| $(label "$f") | skipped: $(head -c 120 "$tmp/err" | tr '\n|' '  ') | | | | | |"
        continue
    fi
    sun=$(python3 -c "
import json, math, sys
d = json.load(open(sys.argv[1]))
s = d['sun']
if s is None:
    print('none: ' + d['sunReason'].replace('|', ' ') + ' | | ')
else:
    t = s['to_sun']
    el = math.degrees(math.asin(max(-1, min(1, t[1])))); az = math.degrees(math.atan2(t[2], t[0]))
    print('el %.1f, az %.1f | %.2f | %.2f deg' % (el, az, s['share'], s['angular_radius_deg']))
" "$tmp/sh.json")
    a=$(l2 "$tmp/a.json"); b=$(l2 "$tmp/b.json")
    ratio=$(python3 -c "import sys; print('%.2f' % (float(sys.argv[1]) / float(sys.argv[2])))" "$a" "$b")
    echo "| $(label "$f") | $sun | $a | $b | $ratio |"
done
