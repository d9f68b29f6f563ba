// SPDX-License-Identifier: Apache-2.0
// Shared loading for the profile consumer tests: the fixture written by probe_profile_fixtures
// (path in $PROBE_PROFILE_FIXTURE) and the npm packages installed by `npm ci` in tests/js.
// When node_modules or the fixture is missing, every test is skipped with a message that
// contains PROBE-SKIP (ctest marks such a run as skipped, not passed).
import { readFileSync, existsSync } from "node:fs";

export function loadFixture() {
    const path = process.env.PROBE_PROFILE_FIXTURE;
    if (!path || !existsSync(path)) {
        return { skip: `PROBE-SKIP: no fixture (set PROBE_PROFILE_FIXTURE to the output of probe_profile_fixtures --json; got '${path ?? ""}')` };
    }
    return { fixture: JSON.parse(readFileSync(path, "utf8")) };
}

export async function importPackage(spec) {
    try {
        return { module: await import(spec) };
    } catch (e) {
        return { skip: `PROBE-SKIP: cannot import '${spec}' (${e.code ?? e.message}); run 'npm ci' in tests/js` };
    }
}

export function maxAbs(rows) {
    let m = 0;
    for (const r of rows) for (const v of r) m = Math.max(m, Math.abs(v));
    return m;
}

// Babylon.js's computeEnvironmentIrradiance (harmonicsFunctions.fx, SPHERICAL_HARMONICS branch)
// at normal n of Babylon's frame, transcribed: babylon.test.mjs checks that the installed shader
// still has exactly this polynomial.
export function computeEnvironmentIrradiance(h, n) {
    const [x, y, z] = n;
    const terms = [
        [h.l00, 1], [h.l1_1, y], [h.l10, z], [h.l11, x], [h.l2_2, y * x], [h.l2_1, y * z],
        [h.l20, 3.0 * z * z - 1.0], [h.l21, z * x], [h.l22, x * x - y * y],
    ];
    const out = [0, 0, 0];
    for (const [v, p] of terms) {
        out[0] += v.x * p;
        out[1] += v.y * p;
        out[2] += v.z * p;
    }
    return out;
}
