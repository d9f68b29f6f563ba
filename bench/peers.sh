#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# probe against Filament's cmgen (Debian package libfilament-tools) on the same inputs, whole
# processes in turns (bench/proc_time.py: RUNS rounds, min and median wall time, peak RSS), and
# the ratio table of docs/performance.md#peers (ratio = cmgen median / probe median: > 1 means
# probe is faster). Rows:
#   SH              shproject IN -o sh.json                      cmgen --sh=3 --sh-output=sh.txt IN
#   irradiance SH   irradiance IN --layout faces --face 128      cmgen --size=128 --ibl-irradiance=DIR IN
#   irradiance exact  the same with --method exact               the same cmgen run
# (cmgen has no exact irradiance: its --ibl-irradiance is a Monte-Carlo integral of a 128^2 cube.)
# Without cmgen the probe times alone are printed.
#   bench/peers.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [RUNS (5)] [THREADS (0 = default)]
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
runs="${3:-5}"
threads="${4:-0}"
here="$(cd "$(dirname "$0")" && pwd)"
[[ -f "$dir/bench_sky_sun_2048x1024.hdr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cmgen="$(command -v cmgen || true)"
topt=()
[[ $threads != 0 ]] && topt=(--threads "$threads")
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), runs $runs"
printf "%-26s %-17s %20s %20s %9s %9s %8s\n" input row "probe min/med ms" "cmgen min/med ms" "probe MB" "cmgen MB" ratio
for size in 1024x512 2048x1024; do
  f="$dir/bench_sky_sun_$size.hdr"
  [[ -f "$f" ]] || continue
  for row in sh irr-sh irr-exact; do
    case $row in
      sh)
        probe=("$build/bin/shproject" "$f" -o "$out/sh.json" "${topt[@]}")
        peer=("$cmgen" -q --sh=3 --sh-output="$out/sh.txt" "$f") ;;
      irr-sh)
        probe=("$build/bin/irradiance" "$f" --layout faces --face 128 -o "$out/i_%s.exr" -q "${topt[@]}")
        peer=("$cmgen" -q --size=128 --ibl-irradiance="$out/cm" "$f") ;;
      irr-exact)
        probe=("$build/bin/irradiance" "$f" --method exact --layout faces --face 128 -o "$out/x_%s.exr" -q "${topt[@]}")
        peer=("$cmgen" -q --size=128 --ibl-irradiance="$out/cm" "$f") ;;
    esac
    mkdir -p "$out/cm"
    if [[ -n $cmgen ]]; then
      mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" -- "${probe[@]}" --- "${peer[@]}")
      read -r pmin pmed prss <<<"${lines[0]}"
      read -r cmin cmed crss <<<"${lines[1]}"
      ratio="$(awk -v a="$cmed" -v b="$pmed" 'BEGIN{printf "%.2fx", a/b}')"
    else
      mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" -- "${probe[@]}")
      read -r pmin pmed prss <<<"${lines[0]}"
      cmin=- cmed=- crss=- ratio=-
    fi
    printf "%-26s %-17s %9s/%-10s %9s/%-10s %9s %9s %8s\n" "$(basename "$f")" "$row" "$pmin" "$pmed" "$cmin" "$cmed" \
      "$prss" "$crss" "$ratio"
  done
done
