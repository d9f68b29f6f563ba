#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# Filament cmgen's GGX prefilter against probe's `specular` on the same map, at the one level whose
# roughness both chains define alike: the last (r = 1 in both; cmgen's level 0 is point-sampled where
# probe's is the texel mean, and its levels between follow its own roughness curve). probe's levels are held
# within 2e-3 of the level maximum of the slow oracle for r >= 0.25 (docs/specular.md#error-bounds),
# so the difference at r = 1 is cmgen's error against that oracle to within 2e-3.
# cmgen reads a lat-long with the openexr convention and mirrors its cube (its default), which
# puts its faces in probe's GL orientation; probe is run with --latlong-convention openexr.
#   bench/specular_vs_cmgen.sh BUILD MAP [SIZE [MIN_LOD]]   (docs/performance.md#specular-ggx-prefilter)
set -euo pipefail
build=$1 map=$2 size=${3:-128} minlod=${4:-16}
command -v cmgen >/dev/null || { echo "cmgen (Debian libfilament-tools) is not installed" >&2; exit 3; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
levels=0
for ((s = size; s >= minlod; s /= 2)); do levels=$((levels + 1)); done
cmgen -q --format=exr --size="$size" --ibl-min-lod-size="$minlod" --ibl-ld="$work/cmgen" "$map"
"$build/bin/specular" "$map" --size "$size" --levels "$levels" --latlong-convention openexr \
  -o "$work/probe_%l_%f.exr" -q > /dev/null
stem=$(basename "${map%.*}")
python3 - "$work" "$stem" "$levels" <<'PY'
import re, subprocess, sys
work, stem, levels = sys.argv[1], sys.argv[2], int(sys.argv[3])
def read(path):
    out = subprocess.run(["oiiotool", "--dumpdata:empty=0", path], capture_output=True, text=True, check=True).stdout
    return {(int(m[1]), int(m[2])): [float(v) for v in m[3].split()[:3]]
            for m in re.finditer(r"Pixel \((\d+), (\d+)\): ([-0-9.e+ ]+)", out)}
for level in (levels - 1,):
    worst = peak = se = sr = 0.0
    for f in ("px", "nx", "py", "ny", "pz", "nz"):
        a = read(f"{work}/cmgen/{stem}/m{level}_{f}.exr")
        b = read(f"{work}/probe_{level}_{f}.exr")
        for key, y in b.items():
            for c in range(3):
                d = a[key][c] - y[c]
                worst, peak = max(worst, abs(d)), max(peak, abs(y[c]))
                se, sr = se + d * d, sr + y[c] * y[c]
    print(f"level {level}: cmgen - probe, max |d| / level max {worst / peak:.4f}, relative L2 {(se / sr) ** 0.5:.4f}")
PY
