#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# How specular's time and memory grow with the input and the output size: every input of
# `probe_make_samples --bench` (float lat-long EXR sky with a sun, 1024x512 ... 8192x4096) into
# faces of 128, 256 and 512 with the default levels (down to 16^2), EXR faces, whole processes
# in turns (bench/proc_time.py --cpu: min and median wall ms, peak RSS MB, median CPU ms).
#   bench/specular_scaling.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [RUNS (3)] [THREADS (0 = default)]
# SIZES="128 256 512" and INPUTS="1024x512 2048x1024 4096x2048 8192x4096" choose rows.
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
runs="${3:-3}"
threads="${4:-0}"
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
topt=()
[[ $threads != 0 ]] && topt=(--threads "$threads")
[[ -f "$dir/bench_sky_sun_1024x512.exr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), runs $runs"
printf "%-12s %6s %7s %10s %10s %9s %10s\n" input size levels "min ms" "median ms" "RSS MB" "CPU ms"
for input in ${INPUTS:-1024x512 2048x1024 4096x2048 8192x4096}; do
  f="$dir/bench_sky_sun_$input.exr"
  [[ -f $f ]] || continue
  for size in ${SIZES:-128 256 512}; do
    levels=$(awk -v s="$size" 'BEGIN{l=1; while (s > 16) {s /= 2; l++} print l}')
    read -r tmin tmed rss cpu < <(python3 "$here/proc_time.py" -n "$runs" --cpu -- \
      "$build/bin/specular" "$f" --size "$size" -o "$out/s_%l_%f.exr" -q "${topt[@]}")
    printf "%-12s %6s %7s %10s %10s %9s %10s\n" "$input" "$size" "$levels" "$tmin" "$tmed" "$rss" "$cpu"
  done
done
