#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Checks that every C++ file of the repository is formatted with the committed .clang-format
# (clang-format --dry-run -Werror). Exit 0 when all are; otherwise clang-format's diagnostics and
# exit 1. Run `clang-format -i FILE...` to fix.
#   scripts/check_format.sh [CLANG_FORMAT]
set -euo pipefail
cd "$(dirname "$0")/.."
cf="${1:-clang-format}"
command -v "$cf" >/dev/null || { echo "check_format: $cf not found" >&2; exit 1; }
if git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  mapfile -t files < <(git ls-files --cached --others --exclude-standard '*.cpp' '*.h')
else
  mapfile -t files < <(find libprobe tools tests bench fuzz -name '*.cpp' -o -name '*.h' | sort)
fi
"$cf" --dry-run -Werror "${files[@]}"
echo "check_format: ${#files[@]} files formatted"
