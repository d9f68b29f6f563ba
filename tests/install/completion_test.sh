#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Drives the generated bash completions through bash's own machinery (docs/build.md#completions):
# each script is sourced, `complete -p TOOL` must name its function, and that function, called the
# way readline calls it (COMP_WORDS, COMP_CWORD), must offer every option --help lists (and only
# those), the values of enumerated options, and file names elsewhere.
#   completion_test.sh BIN_DIR COMPLETIONS_DIR
set -uo pipefail
bin=$1; comp=$2
fails=0
fail() { echo "completion_test: FAIL: $*" >&2; fails=$((fails + 1)); }
complete_words() {  # complete_words TOOL WORD... -> COMPREPLY for the last word
  local tool=$1; shift
  local spec fn
  spec=$(complete -p "$tool" 2>/dev/null) || { fail "no completion registered for $tool"; return; }
  fn=$(sed -E 's/.* -F ([^ ]+) .*/\1/' <<<"$spec")
  COMP_WORDS=("$tool" "$@"); COMP_CWORD=$#; COMP_LINE="$tool $*"; COMP_POINT=${#COMP_LINE}
  COMPREPLY=()
  "$fn" "$tool" "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD-1]}"
  printf '%s\n' "${COMPREPLY[@]}" | sort
}
expect() {  # expect "WANTED (sorted, |-separated)" TOOL WORD...
  local want=$1; shift
  local got; got=$(complete_words "$@" | paste -sd '|')
  [[ $got == "$want" ]] || fail "completing '$*': got '$got', want '$want'"
}
tools=(shproject irradiance shadowbake specular probediff)
[[ -x $bin/probeview ]] && tools+=(probeview)
for t in "${tools[@]}"; do
  [[ -f $comp/$t ]] || { fail "missing $comp/$t"; continue; }
  # shellcheck disable=SC1090
  source "$comp/$t"
  help_opts=$("$bin/$t" --help | grep -oE '^  +-[^ ]+' | tr ',' '\n' | sed 's/^ *//' | grep -E '^-' | sort | paste -sd '|')
  expect "$help_opts" "$t" -
done
expect "back|front|none" shadowbake --cull ""
expect "--cull" shadowbake --cu
expect "esm|none|vsm" shadowbake --moments ""
expect "b44|b44a|dwaa|dwab|none|piz|rle|zip|zips" shadowbake --compression ""
expect "babylon|filament|glsl|gltf|hlsl|json|threejs|unity" shproject --format ""
expect "angular" shproject --layout an
expect "--format" shproject --form
expect "exact|sh" irradiance --method ""
expect "cube3x2" irradiance --layout cu
# file names after an option taking a path, and for positionals
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
touch "$tmp/sky one.exr" "$tmp/sky two.exr"
expect "$tmp/sky one.exr|$tmp/sky two.exr" shproject "$tmp/sky"
expect "$tmp/sky one.exr|$tmp/sky two.exr" shadowbake --depfile "$tmp/sky"
((fails == 0)) && echo "completion_test: ok" || exit 1
