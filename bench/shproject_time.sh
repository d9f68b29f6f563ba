#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole-process wall time and peak RSS of shproject against the decode floor: a process that only
# decodes the same file, as fast as it can — bench/decode_floor_exr (OpenEXR alone, 2 threads;
# the fastest of 64-row chunks and the whole image at once) or bench/decode_floor_hdr
# (libprobe's .hdr reader alone; the fastest of 8-, 16- and 64-row chunks). Both sides are whole
# processes, start-up included, run in turns (bench/proc_time.py: RUNS rounds, min and median
# wall time, peak RSS); ratio = shproject median / fastest floor median.
#   bench/shproject_time.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [RUNS (9)]
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
runs="${3:-9}"
here="$(cd "$(dirname "$0")" && pwd)"
[[ -f "$dir/bench_sky_sun_1024x512.exr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
printf "%-28s %18s %18s %9s %9s %8s\n" input "shproject min/med" "floor min/med" "RSS MB" "floor MB" "ratio"
for size in 256x128 1024x512 4096x2048 8192x4096; do
  for ext in exr hdr; do
    f="$dir/bench_sky_sun_$size.$ext"
    [[ $size == 256x128 ]] && f="data_samples/sky_sun_latlong.$ext"
    [[ -f "$f" ]] || continue
    if [[ $ext == exr ]]; then
      floors=("$build/bench/decode_floor_exr" "$f" --threads 2 --chunk 64 --- "$build/bench/decode_floor_exr" "$f" --threads 2 --chunk 0)
    else
      floors=("$build/bench/decode_floor_hdr" "$f" --chunk 8 --- "$build/bench/decode_floor_hdr" "$f" --chunk 16 ---
              "$build/bench/decode_floor_hdr" "$f" --chunk 64)
    fi
    mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" -- "$build/bin/shproject" "$f" --threads 2 --- "${floors[@]}")
    read -r smin smed srss <<<"${lines[0]}"
    best=1
    for ((i = 2; i < ${#lines[@]}; ++i)); do
      read -r _ m _ <<<"${lines[$i]}"
      read -r _ b _ <<<"${lines[$best]}"
      awk -v a="$m" -v b="$b" 'BEGIN{exit !(a<b)}' && best=$i
    done
    read -r amin amed arss <<<"${lines[$best]}"
    printf "%-28s %8s/%-9s %8s/%-9s %9s %9s %7.2fx\n" "$(basename "$f")" "$smin" "$smed" "$amin" "$amed" "$srss" "$arss" \
      "$(awk -v a="$smed" -v b="$amed" 'BEGIN{print a/b}')"
  done
done
