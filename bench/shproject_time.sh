#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole-process wall time and peak RSS of shproject (and of decoding alone, through sh_bench)
# on the benchmark inputs: bench/shproject_time.sh BUILD_DIR BENCH_DIR
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
[[ -f "$dir/bench_sky_sun_1024x512.exr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
printf "%-32s %10s %10s\n" input wall_s peak_MB
for size in 256x128 1024x512 4096x2048 8192x4096; do
  for ext in exr hdr; do
    f="$dir/bench_sky_sun_$size.$ext"
    if [[ $size == 256x128 ]]; then
      f="data_samples/sky_sun_latlong.$ext"
    fi
    [[ -f "$f" ]] || continue
    best=""
    for rep in 1 2 3; do
      out=$( { /usr/bin/time -f "%e %M" "$build/bin/shproject" "$f" --threads 2 >/dev/null; } 2>&1 | tail -1)
      if [[ -z "$best" ]] || awk -v a="${out%% *}" -v b="${best%% *}" 'BEGIN{exit !(a<b)}'; then best="$out"; fi
    done
    printf "%-32s %10s %10.1f\n" "$(basename "$f")" "${best%% *}" "$(awk -v k="${best##* }" 'BEGIN{print k/1024}')"
  done
done
