#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
# The whole test suite: set up (packages, build), the node packages of the JavaScript consumer
# tests, then every ctest (unit, cli, render, slow) on 2 cores.
#   scripts/test.sh [PRESET]      PRESET = release (default; ci, with -Werror, when $CI is true)
set -euo pipefail
cd "$(dirname "$0")/.."
default=release
[[ "${CI:-}" == "true" ]] && default=ci
preset="${1:-$default}"
scripts/setup.sh "$preset"
if command -v npm >/dev/null 2>&1 && [[ -f tests/js/package-lock.json ]]; then
  (cd tests/js && npm ci --no-audit --no-fund --loglevel=error) || echo "test: npm ci failed; the node consumer tests will skip" >&2
fi
# Colour management pinned to the committed config for the whole suite...
OCIO="$PWD/tests/ocio/config.ocio" ctest --preset "$preset"
# ...and the shproject/sample tests once more without $OCIO (the built-in config and the
# start-up shortcut that skips OpenColorIO, what a user without $OCIO gets).
env -u OCIO ctest --preset "$preset" -R "ShprojectCli|DataSamples"
