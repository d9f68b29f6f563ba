#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The speed-up of a second thread by job size on this machine (bench/two_thread_speedup.cpp):
# for each size, RUNS processes of each kind in turns, one job each; prints the median in-process
# wall time of the job on one thread (2 x W) and on two (W each), and their ratio.
#   bench/two_thread_speedup.sh [BUILD_DIR (build/release)] [RUNS (21)]
set -euo pipefail
build="${1:-build/release}"
runs="${2:-21}"
exe="$build/bench/two_thread_speedup"
median() { sort -n | awk '{v[NR] = $1} END {print v[int((NR + 1) / 2)]}'; }
printf "%-12s %12s %12s %8s\n" iterations "1 thread ms" "2 threads ms" speedup
for n in 250000 1000000 4000000 16000000 64000000; do
  seq_t=() par_t=()
  for ((i = 0; i < runs; ++i)); do
    seq_t+=("$("$exe" "$n" seq | cut -d' ' -f1)")
    par_t+=("$("$exe" "$n" par | cut -d' ' -f1)")
  done
  s=$(printf "%s\n" "${seq_t[@]}" | median)
  p=$(printf "%s\n" "${par_t[@]}" | median)
  printf "%-12s %12s %12s %7.2fx\n" "$n" "$s" "$p" "$(awk -v a="$s" -v b="$p" 'BEGIN{print a/b}')"
done
