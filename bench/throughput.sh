#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Does the default thread count ever cost throughput? (docs/performance.md#threads-under-load)
# For each tool, the default threads against --threads 1, in turns (ROUNDS rounds), in three
# scenarios:
#   xargs   16 maps (1024x512 and 4096x2048, EXR and .hdr, four of each) through `xargs -P2`,
#           as a build system runs tools: wall time of the whole batch;
#   hog     one process (the 4096x2048 .hdr; shadowbake: 2CylinderEngine of /work/shared/data, else
#           data_samples/ground_box_sun.gltf, at 2048^2; xargs runs it 16 times) while
#           `yes >/dev/null` keeps one CPU busy;
#   idle    the same process alone.
# Prints, per tool and scenario, the median wall time in ms of each side and default / --threads 1.
#   [TOOLS="shproject ..."] bench/throughput.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [ROUNDS (5)]
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
rounds="${3:-5}"
here="$(cd "$(dirname "$0")" && pwd)"
[[ -f "$dir/bench_sky_sun_4096x2048.hdr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
out="$(mktemp -d)"
hog=""
cleanup() {
  [[ -n $hog ]] && kill "$hog" 2>/dev/null || true
  rm -rf "$out"
}
trap cleanup EXIT
scene="$here/../../shared/data/gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"
[[ -f $scene ]] || scene="$here/../data_samples/ground_box_sun.gltf"
maps=()
for k in 1 2 3 4; do
  for f in "$dir"/bench_sky_sun_1024x512.exr "$dir"/bench_sky_sun_1024x512.hdr "$dir"/bench_sky_sun_4096x2048.exr \
    "$dir"/bench_sky_sun_4096x2048.hdr; do
    maps+=("$f")
  done
done
big="$dir/bench_sky_sun_4096x2048.hdr"

# tool_cmd TOOL INPUT THREADS-ARGS...: the command line of one run of TOOL on INPUT.
tool_cmd() {
  local tool=$1 in=$2
  shift 2
  case $tool in
    shproject) echo "$build/bin/shproject" "$in" -o "$out/$(basename "$in").$RANDOM.json" "$@" ;;
    irradiance) echo "$build/bin/irradiance" "$in" -o "$out/$(basename "$in").$RANDOM.exr" -q "$@" ;;
    irradiance-exact) echo "$build/bin/irradiance" "$in" --method exact --prefilter 4 -o "$out/$(basename "$in").$RANDOM.exr" -q "$@" ;;
    shadowbake) echo "$build/bin/shadowbake" "$scene" --sun 0.3,-1,0.2 --size 2048 -o "$out/shadow$RANDOM" -q "$@" ;;
  esac
}

now_ms() { echo $(($(date +%s%N) / 1000000)); }

batch() {  # batch TOOL THREADS-ARGS...: 16 runs through xargs -P2, wall ms
  local tool=$1
  shift
  local t0 t1
  t0=$(now_ms)
  for f in "${maps[@]}"; do tool_cmd "$tool" "$f" "$@"; done | xargs -P2 -L1 sh -c '"$0" "$@" >/dev/null'
  t1=$(now_ms)
  echo $((t1 - t0))
}

single() {  # single TOOL THREADS-ARGS...: one run, wall ms
  local tool=$1
  shift
  local t0 t1 cmd
  cmd=$(tool_cmd "$tool" "$big" "$@")
  t0=$(now_ms)
  $cmd >/dev/null
  t1=$(now_ms)
  echo $((t1 - t0))
}

median() { sort -n | awk '{a[NR]=$1} END{print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }

echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), rounds $rounds"
printf "%-18s %-6s %14s %14s %8s\n" tool scenario "default ms" "--threads 1" ratio
for tool in ${TOOLS:-shproject irradiance irradiance-exact shadowbake}; do
  for scenario in xargs hog idle; do
    a=() b=()
    if [[ $scenario == hog ]]; then
      yes >/dev/null &
      hog=$!
    fi
    for ((r = 0; r < rounds; ++r)); do
      if [[ $scenario == xargs ]]; then
        a+=("$(batch "$tool")") b+=("$(batch "$tool" --threads 1)")
      else
        a+=("$(single "$tool")") b+=("$(single "$tool" --threads 1)")
      fi
    done
    if [[ -n $hog ]]; then
      kill "$hog"
      wait "$hog" 2>/dev/null || true
      hog=""
    fi
    ma=$(printf "%s\n" "${a[@]}" | median) mb=$(printf "%s\n" "${b[@]}" | median)
    printf "%-18s %-6s %14s %14s %7.2fx\n" "$tool" "$scenario" "$ma" "$mb" "$(awk -v a="$ma" -v b="$mb" 'BEGIN{print a/b}')"
  done
done
