#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Extracts the README's example block (the ```sh block after the "<!-- examples" marker) and runs
# it verbatim with bash -e, from a scratch folder laid out like the repository root after the
# first set-up command (data_samples/ and build/release/bin/ link to this checkout and build);
# then every ```sh block of docs/*.md that starts with `B=build/release/bin` (those using probeview
# only when it is built).
#   readme_examples_test.sh SOURCE_DIR BIN_DIR WORK [readme|docs]
set -euo pipefail
src=$(cd "$1" && pwd); bin=$(cd "$2" && pwd); work=$3; what=${4:-readme}
fail() { echo "readme_examples_test: FAIL: $*" >&2; exit 1; }
rm -rf "$work"; mkdir -p "$work/build/release"
ln -s "$src/data_samples" "$work/data_samples"
ln -s "$bin" "$work/build/release/bin"
if [[ $what == readme ]]; then
awk '/^<!-- examples/ {on = 1; next} on && /^```sh/ {inside = 1; next} inside && /^```/ {exit} inside {print}' \
  "$src/README.md" >"$work/examples.sh"
[[ $(grep -c '\$B/' "$work/examples.sh") -ge 5 ]] || fail "no example block found in README.md"
cd "$work"
bash -euo pipefail examples.sh >stdout.txt 2>stderr.txt || { cat stderr.txt >&2; fail "the README examples failed"; }
[[ -s sky.json && -s irr.exr ]] || fail "the examples did not write sky.json and irr.exr"
exrs=$(ls data_samples/*.exr | wc -l)
[[ $(ls sh/*.json | wc -l) -eq $exrs ]] || fail "--out-dir wrote $(ls sh | wc -l) files for $exrs inputs"
grep -q '"profile": "threejs"' stdout.txt || fail "the threejs example printed no three.js profile"
echo "readme_examples_test: ok (README: $(grep -c '\$B/' examples.sh) commands)"
exit 0
fi

# the docs' example blocks, each in a fresh folder
n=0
for page in "$src"/docs/*.md; do
  awk -v out="$work/docs_$(basename "$page" .md)" '
    /^```sh/ {inside = 1; first = 1; k++; next}
    inside && /^```/ {inside = 0; next}
    inside && first {first = 0; keep = ($0 == "B=build/release/bin"); f = out "_" k ".sh"}
    inside && keep {print > f}' "$page"
done
for block in "$work"/docs_*.sh; do
  [[ -e $block ]] || continue
  if grep -q 'probeview' "$block" && [[ ! -x $bin/probeview ]]; then continue; fi
  d="$work/run_$(basename "$block" .sh)"
  mkdir -p "$d/build/release"
  ln -s "$src/data_samples" "$d/data_samples"
  ln -s "$bin" "$d/build/release/bin"
  (cd "$d" && bash -euo pipefail "$block" >stdout.txt 2>stderr.txt) || { cat "$d/stderr.txt" >&2; fail "$(basename "$block"): a docs example failed"; }
  n=$((n + 1))
done
((n > 0)) || fail "no docs example block found"
echo "readme_examples_test: ok (docs: $n blocks)"
