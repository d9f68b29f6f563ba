#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# No function in libprobe/ or tools/ is longer than 120 lines: clang-tidy's
# readability-function-size (LineThreshold 120) on every translation unit of the build's
# compile_commands.json under libprobe/ and tools/, headers of the same trees included.
# Exit 0 when none is; otherwise clang-tidy's diagnostics and exit 1. The build's own warning
# flags are GCC's: clang's compiler diagnostics are not this check's business (a GCC-only
# -Wno-... under -Werror would otherwise fail it).
#   scripts/check_function_size.sh BUILD_DIR [CLANG_TIDY]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:?usage: check_function_size.sh BUILD_DIR [CLANG_TIDY]}"
tidy="${2:-clang-tidy}"
[[ -f "$build/compile_commands.json" ]] || { echo "check_function_size: $build/compile_commands.json missing" >&2; exit 1; }
root="$PWD"
mapfile -t units < <(python3 - "$build/compile_commands.json" "$root" <<'PY'
import json, os, sys
root = sys.argv[2]
seen = set()
for e in json.load(open(sys.argv[1])):
    f = os.path.normpath(os.path.join(e["directory"], e["file"]))
    rel = os.path.relpath(f, root)
    if rel.startswith(("libprobe/", "tools/")) and not rel.endswith("_test.cpp") and f not in seen:
        seen.add(f)
        print(f)
PY
)
config="{Checks: '-*,readability-function-size', WarningsAsErrors: 'readability-function-size', \
CheckOptions: [{key: readability-function-size.LineThreshold, value: 120}]}"
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0
printf '%s\n' "${units[@]}" |
  xargs -P "$(nproc)" -n 4 "$tidy" -p "$build" --quiet --config="$config" \
        --extra-arg=-Wno-unknown-warning-option \
        --header-filter="^$root/(libprobe|tools)/" >"$log" 2>&1 || status=1
grep -E "warning:|error:" "$log" | grep -v "warnings generated" | sort -u || true
if ((status)); then
  echo "check_function_size: functions longer than 120 lines (see above)" >&2
  exit 1
fi
echo "check_function_size: ${#units[@]} translation units, no function over 120 lines"
