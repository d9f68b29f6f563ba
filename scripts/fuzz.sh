#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Bounded libFuzzer runs of every fuzz target (docs/reliability.md#fuzzing): builds the `fuzz`
# preset (clang 14, ASan + UBSan, coverage-instrumented libprobe), then runs each target for
# SECONDS on its seed corpus and dictionary, into a fresh corpus folder outside the tree. Fails
# when a target finds a crash, a leak, a timeout or an out-of-memory input; the reproducer is
# left in build/fuzz/findings/TARGET/.
#   scripts/fuzz.sh [SECONDS]   (default 60 per target)
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
targets=(image exr shjson gltf depfile)
scripts/setup.sh fuzz "${targets[@]/#/probe_fuzz_}"
work=$(mktemp -d "${TMPDIR:-/tmp}/probe-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT
findings="$PWD/build/fuzz/findings"
rm -rf "$findings"
status=0
for t in "${targets[@]}"; do
  mkdir -p "$work/$t" "$findings/$t"
  args=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1
        -artifact_prefix="$findings/$t/")
  [[ -f fuzz/$t.dict ]] && args+=(-dict="fuzz/$t.dict")
  # libFuzzer writes new inputs to the first folder ($work) and only reads the seed corpus
  if build/fuzz/fuzz/probe_fuzz_"$t" "${args[@]}" "$work/$t" "fuzz/corpus/$t" >"$work/$t.log" 2>&1; then
    echo "fuzz: $t: $(grep -E '^stat::number_of_executed_units' "$work/$t.log" | awk '{print $2}') runs in ${seconds} s, no finding"
  else
    status=1
    echo "fuzz: $t: FAILED, reproducer in $findings/$t/" >&2
    grep -E 'ERROR|SUMMARY|==[0-9]+==' "$work/$t.log" | head -20 >&2
  fi
done
exit $status
