#!/bin/sh
# SPDX-License-Identifier: Apache-2.0
# Produces the tables of docs/irradiance.md:
#   1. SH (order 2, --window none) against the exact convolution, per map, luminance (docs/conventions.md#errors-where-values-reach-zero);
#   2. --prefilter N against the full-resolution exact sum, per map.
# Usage: scripts/irradiance_table.sh [IRRADIANCE_BINARY] > table.md
# Maps: ../shared/data/envmaps (PROBE_SHARED_DATA_DIR) and Debian's blender-data studio HDRIs
# (/usr/share/blender/datafiles/studiolights/world, `apt-get install blender-data`); absent sets
# are skipped. Output maps: 128x64 gltf lat-long (the exact method's full-resolution target).
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
bin=${1:-$here/build/bin/irradiance}
data=${PROBE_SHARED_DATA_DIR:-$here/../shared/data}/envmaps
blender=/usr/share/blender/datafiles/studiolights/world
size=${IRRADIANCE_TABLE_SIZE:-128x64}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

maps=""
for f in "$data"/*/*.exr "$data"/*/*.hdr "$data"/*/*.dds "$blender"/*.exr; do
    [ -f "$f" ] && maps="$maps $f"
done

field() {  # field REPORT CHANNEL KEY
    python3 -c "import json,sys; print('%.3e' % json.load(open(sys.argv[1]))['errors'][sys.argv[2]][sys.argv[3]])" "$1" "$2" "$3"
}
label() { echo "$1" | sed -e "s|$data/||" -e "s|$blender/|blender-data/|"; }

echo "### SH order 2 (window none) vs exact, $size output, luminance"
echo
echo "| map | mean rel | max rel | rel L2 | max rel to max | worst-channel rel L2 |"
echo "|---|---|---|---|---|---|"
for f in $maps; do
    if ! "$bin" "$f" --compare --report "$tmp/r.json" --size "$size" -q >/dev/null 2>"$tmp/err"; then
        echo "| $(label "$f") | skipped: $(head -c 120 "$tmp/err" | tr '\n|' '  ') | | | | |"
        continue
    fi
    worst=$(python3 -c "import json,sys; e=json.load(open(sys.argv[1]))['errors']; print('%.3e' % max(e[c]['rel_l2'] for c in 'rgb'))" "$tmp/r.json")
    echo "| $(label "$f") | $(field "$tmp/r.json" luminance mean_rel) | $(field "$tmp/r.json" luminance max_rel) | $(field "$tmp/r.json" luminance rel_l2) | $(field "$tmp/r.json" luminance max_rel_to_max) | $worst |"
done

echo
echo "### --prefilter N vs the full-resolution exact sum, $size output, luminance"
echo
echo "| map | N=2 max rel | N=2 max rel to max | N=4 max rel | N=4 max rel to max | N=8 max rel | N=8 max rel to max |"
echo "|---|---|---|---|---|---|---|"
for f in $maps; do
    if ! "$bin" "$f" --method exact -o "$tmp/full.exr" --size "$size" -q 2>"$tmp/err"; then
        echo "| $(label "$f") | skipped: $(head -c 120 "$tmp/err" | tr '\n|' '  ') | | | | | |"
        continue
    fi
    row="| $(label "$f") |"
    for n in 2 4 8; do
        "$bin" "$f" --method exact --prefilter $n -o "$tmp/pre.exr" --size "$size" -q
        "$bin" --compare "$tmp/pre.exr" "$tmp/full.exr" --report "$tmp/p.json" -q >/dev/null
        row="$row $(field "$tmp/p.json" luminance max_rel) | $(field "$tmp/p.json" luminance max_rel_to_max) |"
    done
    echo "$row"
done
