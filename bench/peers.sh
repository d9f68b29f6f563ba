#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# probe against Filament's cmgen (Debian package libfilament-tools) on the same inputs, whole
# processes in turns (bench/proc_time.py: RUNS rounds, min and median wall time, peak RSS), and
# the ratio table of docs/performance.md#peers (ratio = cmgen median / probe median: > 1 means
# probe is faster). Rows:
#   SH              shproject IN -o sh.json                      cmgen --sh=3 --sh-output=sh.txt IN
#   irradiance SH   irradiance IN --layout faces --face 128      cmgen --size=128 --ibl-irradiance=DIR IN
#   irradiance exact  the same with --method exact               the same cmgen run
#   specular        specular IN --size 256 (5 levels, 256..16)   cmgen -f exr --size=256 --ibl-min-lod-size=16 --ibl-ld=DIR IN
# (cmgen has no exact irradiance: its --ibl-irradiance is a Monte-Carlo integral of a 128^2 cube.)
# Without cmgen the probe times alone are printed.
# Shadows, against Mesa's llvmpipe through probeview (when built with OSMesa), whole processes:
#   shadowbake SCENE --sun 0.3,-1,0.2 --size S   probeview --light-depth SIDECAR SCENE (same maps)
# on 2CylinderEngine (../shared/data/gltf, when present) and the scenes of bench/dense_scene
# (height field and random small triangles, 62k / 1M / 4M triangles, written once into
# BENCH_DIR/dense), at S = 2048 and 4096; ratio = probeview median / shadowbake median, and the
# median CPU times (user + system, all threads) beside, the figure to compare on a loaded machine.
# SHADOW_BEFORE=OTHER_BUILD_DIR adds an earlier shadowbake to the same turns (before/after columns:
# its median, its CPU time and the speed-up) and checks with cmp that both write the same maps.
# PEERS=env or PEERS=shadow runs only the cmgen or only the llvmpipe rows; ENV_ROWS="sh irr-sh
# irr-exact specular" (the default) chooses cmgen rows. cmgen rows print the median CPU time
# (user + system, all threads) of both beside the wall times.
# SHADOW_SCENES="heightfield:62000 random:1000000 ..." and SHADOW_SIZES="2048 4096" choose rows.
#   bench/peers.sh [BUILD_DIR (build/release)] [BENCH_DIR (/tmp/bench)] [RUNS (5)] [THREADS (0 = default)]
set -euo pipefail
build="${1:-build/release}"
dir="${2:-/tmp/bench}"
runs="${3:-5}"
threads="${4:-0}"
here="$(cd "$(dirname "$0")" && pwd)"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cmgen="$(command -v cmgen || true)"
topt=()
[[ $threads != 0 ]] && topt=(--threads "$threads")
echo "# $(date -u '+%Y-%m-%d %H:%M UTC'), $(nproc) CPUs, load $(cut -d' ' -f1-3 /proc/loadavg), runs $runs"
if [[ ${PEERS:-all} != shadow ]]; then
[[ -f "$dir/bench_sky_sun_2048x1024.hdr" ]] || "$build/bin/probe_make_samples" --bench "$dir" -q
printf "%-26s %-17s %20s %20s %9s %9s %8s %11s %11s %9s\n" input row "probe min/med ms" "cmgen min/med ms" "probe MB" \
  "cmgen MB" ratio "probe CPU" "cmgen CPU" "CPU ratio"
for size in 1024x512 2048x1024; do
  f="$dir/bench_sky_sun_$size.hdr"
  [[ -f "$f" ]] || continue
  for row in ${ENV_ROWS:-sh irr-sh irr-exact specular}; do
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
      specular)
        probe=("$build/bin/specular" "$f" --size 256 -o "$out/s_%l_%f.exr" -q "${topt[@]}")
        peer=("$cmgen" -q --format=exr --size=256 --ibl-min-lod-size=16 --ibl-ld="$out/cm" "$f") ;;
    esac
    mkdir -p "$out/cm"
    if [[ -n $cmgen ]]; then
      mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" --cpu -- "${probe[@]}" --- "${peer[@]}")
      read -r pmin pmed prss pcpu <<<"${lines[0]}"
      read -r cmin cmed crss ccpu <<<"${lines[1]}"
      ratio="$(awk -v a="$cmed" -v b="$pmed" 'BEGIN{printf "%.2fx", a/b}')"
      cratio="$(awk -v a="$ccpu" -v b="$pcpu" 'BEGIN{printf "%.2fx", a/b}')"
    else
      mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" --cpu -- "${probe[@]}")
      read -r pmin pmed prss pcpu <<<"${lines[0]}"
      cmin=- cmed=- crss=- ratio=- ccpu=- cratio=-
    fi
    printf "%-26s %-17s %9s/%-10s %9s/%-10s %9s %9s %8s %11s %11s %9s\n" "$(basename "$f")" "$row" "$pmin" "$pmed" \
      "$cmin" "$cmed" "$prss" "$crss" "$ratio" "$pcpu" "$ccpu" "$cratio"
  done
done

fi

# shadows against llvmpipe
[[ ${PEERS:-all} != env && -x "$build/bin/probeview" && -x "$build/bin/shadowbake" ]] || exit 0
mkdir -p "$dir/dense"
scenes=()
engine="$here/../../shared/data/gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb"
[[ -f $engine && -z ${SHADOW_SCENES:-} ]] && scenes+=("$engine")
for spec in ${SHADOW_SCENES:-heightfield:62000 random:62000 heightfield:1000000 random:1000000 heightfield:4000000 random:4000000}; do
  g="$dir/dense/${spec%%:*}_${spec##*:}.gltf"
  [[ -f $g ]] || "$build/bench/dense_scene" "${spec%%:*}" "${spec##*:}" "$g" >/dev/null
  scenes+=("$g")
done
before="${SHADOW_BEFORE:-}"
printf "\n%-26s %6s %20s %20s %9s %9s %8s %16s" scene size "shadowbake min/med ms" "llvmpipe min/med ms" \
  "probe MB" "GL MB" ratio "CPU ms probe/GL"
[[ -n $before ]] && printf " %20s %8s" "before med/CPU ms" "speed-up"
printf "\n"
for g in "${scenes[@]}"; do
  for size in ${SHADOW_SIZES:-2048 4096}; do
    "$build/bin/shadowbake" "$g" --sun 0.3,-1,0.2 --size "$size" -o "$out/sb" -q "${topt[@]}"
    probe=("$build/bin/shadowbake" "$g" --sun 0.3,-1,0.2 --size "$size" -o "$out/sb" -q "${topt[@]}")
    peer=(env LP_NUM_THREADS="${threads/#0/$(nproc)}" "$build/bin/probeview" --light-depth "$out/sb.json" "$g" -o "$out/gl/" -q)
    mkdir -p "$out/gl"
    cmds=("${probe[@]}" --- "${peer[@]}")
    if [[ -n $before ]]; then
      old=("$before/bin/shadowbake" "$g" --sun 0.3,-1,0.2 --size "$size" -o "$out/old" -q "${topt[@]}")
      "${old[@]}"
      for m in "$out"/sb_*.exr; do cmp "$m" "$out/old${m#"$out"/sb}" || { echo "maps differ: $g $size" >&2; exit 1; }; done
      cmds+=(--- "${old[@]}")
    fi
    mapfile -t lines < <(python3 "$here/proc_time.py" -n "$runs" --cpu -- "${cmds[@]}")
    read -r pmin pmed prss pcpu <<<"${lines[0]}"
    read -r cmin cmed crss ccpu <<<"${lines[1]}"
    printf "%-26s %6s %9s/%-10s %9s/%-10s %9s %9s %8s %16s" "$(basename "$g")" "$size" "$pmin" "$pmed" "$cmin" "$cmed" \
      "$prss" "$crss" "$(awk -v a="$cmed" -v b="$pmed" 'BEGIN{printf "%.2fx", a/b}')" "$pcpu/$ccpu"
    if [[ -n $before ]]; then
      read -r omin omed orss ocpu <<<"${lines[2]}"
      printf " %9s/%-10s %8s" "$omed" "$ocpu" "$(awk -v a="$ocpu" -v b="$pcpu" 'BEGIN{printf "%.2fx", a/b}')"
    fi
    printf "\n"
  done
done
