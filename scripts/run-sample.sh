#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The main job on data_samples/: set up (packages; a Release build of the command-line tools and
# their plugins only, no tests or benchmarks) if needed, then print the SH
# JSON of the sample sky.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh release shproject irradiance shadowbake specular probediff
exec build/release/bin/shproject data_samples/sky_sun_latlong.exr "$@"
