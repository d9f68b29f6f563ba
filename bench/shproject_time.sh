#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Whole-process wall time and peak RSS of shproject against the decode floor, a process that only
# decodes the same file (bench/decode_floor_exr: OpenEXR alone, 2 threads, the faster of 64-row
# chunks and the whole image at once; bench/decode_floor_hdr: libprobe's .hdr reader alone, the
# faster of 64- and 16-row chunks), on
# the benchmark inputs. Both sides are whole processes, start-up included (bench/proc_time.py:
# RUNS runs each, the minimum and median wall time, the peak RSS).
#   bench/shproject_time.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [RUNS (7)]
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
runs="${3:-7}"
here="$(cd "$(dirname "$0")" && pwd)"
pt() { python3 "$here/proc_time.py" -n "$runs" -- "$@"; }
[[ -f "$dir/bench_sky_sun_1024x512.exr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
printf "%-28s %18s %18s %9s %9s %8s\n" input "shproject min/med" "floor min/med" "RSS MB" "floor MB" "ratio"
for size in 256x128 1024x512 4096x2048 8192x4096; do
  for ext in exr hdr; do
    f="$dir/bench_sky_sun_$size.$ext"
    [[ $size == 256x128 ]] && f="data_samples/sky_sun_latlong.$ext"
    [[ -f "$f" ]] || continue
    read -r smin smed srss < <(pt "$build/bin/shproject" "$f" --threads 2)
    if [[ $ext == exr ]]; then
      read -r amin amed arss < <(pt "$build/bench/decode_floor_exr" "$f" --threads 2 --chunk 64)
      read -r bmin bmed brss < <(pt "$build/bench/decode_floor_exr" "$f" --threads 2 --chunk 0)
      if awk -v a="$bmed" -v b="$amed" 'BEGIN{exit !(a<b)}'; then amin=$bmin amed=$bmed arss=$brss; fi
    else
      read -r amin amed arss < <(pt "$build/bench/decode_floor_hdr" "$f" --chunk 64)
      read -r bmin bmed brss < <(pt "$build/bench/decode_floor_hdr" "$f" --chunk 16)
      if awk -v a="$bmed" -v b="$amed" 'BEGIN{exit !(a<b)}'; then amin=$bmin amed=$bmed arss=$brss; fi
    fi
    printf "%-28s %8s/%-9s %8s/%-9s %9s %9s %7.2fx\n" "$(basename "$f")" "$smin" "$smed" "$amin" "$amed" "$srss" "$arss" \
      "$(awk -v a="$smed" -v b="$amed" 'BEGIN{print a/b}')"
  done
done
