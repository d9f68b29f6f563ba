#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Extracts the README's example block (the ```sh block after the "<!-- examples" marker) and runs
# it verbatim with bash -e, from a scratch folder laid out like the repository root after the
# first set-up command (data_samples/ and build/release/bin/ link to this checkout and build).
#   readme_examples_test.sh SOURCE_DIR BIN_DIR WORK
set -euo pipefail
src=$(cd "$1" && pwd); bin=$(cd "$2" && pwd); work=$3
fail() { echo "readme_examples_test: FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work/build/release"
ln -s "$src/data_samples" "$work/data_samples"
ln -s "$bin" "$work/build/release/bin"
awk '/^<!-- examples/ {on = 1; next} on && /^```sh/ {inside = 1; next} inside && /^```/ {exit} inside {print}' \
  "$src/README.md" >"$work/examples.sh"
[[ $(grep -c '\$B/' "$work/examples.sh") -ge 5 ]] || fail "no example block found in README.md"
cd "$work"
bash -euo pipefail examples.sh >stdout.txt 2>stderr.txt || { cat stderr.txt >&2; fail "the README examples failed"; }
[[ -s sky.json && -s irr.exr ]] || fail "the examples did not write sky.json and irr.exr"
exrs=$(ls data_samples/*.exr | wc -l)
[[ $(ls sh/*.json | wc -l) -eq $exrs ]] || fail "--out-dir wrote $(ls sh | wc -l) files for $exrs inputs"
grep -q '"profile": "threejs"' stdout.txt || fail "the threejs example printed no three.js profile"
echo "readme_examples_test: ok ($(grep -c '\$B/' examples.sh) commands)"
