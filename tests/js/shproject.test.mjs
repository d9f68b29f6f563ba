// SPDX-License-Identifier: Apache-2.0
// End to end: the real shproject CLI ($PROBE_SHPROJECT) on a real map ($PROBE_SHPROJECT_INPUT),
// its --format threejs / gltf / babylon documents read by the real three.js and Babylon.js, against
// E(n) = (n,1)^T M (n,1) from the matrices of its own default --format json document, at 100
// pseudo-random normals, for the unwindowed and a windowed projection.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync } from "node:fs";
import { importPackage } from "./fixture.mjs";

const kSixDigitTol = 1e-5;  // three.js's 6-digit constants (see threejs.test.mjs)
const kDoubleTol = 1e-12;   // Babylon: exact constants in doubles (see babylon.test.mjs)

const bin = process.env.PROBE_SHPROJECT;
const input = process.env.PROBE_SHPROJECT_INPUT;
const { module: THREE, skip: threeSkip } = await importPackage("three");
const { module: BSP, skip: babylonSkip } = await importPackage("@babylonjs/core/Maths/sphericalPolynomial.js");
let skip = threeSkip ?? babylonSkip;
if (!skip && !(bin && existsSync(bin))) skip = `PROBE-SKIP: shproject not found (PROBE_SHPROJECT='${bin ?? ""}')`;
if (!skip && !(input && existsSync(input))) skip = `PROBE-SKIP: input map not found (PROBE_SHPROJECT_INPUT='${input ?? ""}')`;
if (skip) console.log(skip);

// Every document reads the map the same way (the engine mappings of the profiles, which differ,
// are tested in mapping.test.mjs).
function run(args) {
    return execFileSync(bin, [input, "--latlong-convention", "gltf", ...args], { encoding: "utf8" });
}

// A 64-bit LCG is enough for test normals (uniform on the sphere; fixed seed).
function normals(count) {
    let s = 12345n;
    const next = () => {
        s = (s * 6364136223846793005n + 1442695040888963407n) & 0xFFFFFFFFFFFFFFFFn;
        return Number(s >> 11n) / 2 ** 53 * 2 - 1;
    };
    const out = [];
    for (let k = 0; k < count; ++k) {
        const z = next(), phi = Math.PI * next(), r = Math.sqrt(1 - z * z);
        out.push([r * Math.cos(phi), r * Math.sin(phi), z]);
    }
    return out;
}

function quadric(m, n) {
    const v = [n[0], n[1], n[2], 1];
    let e = 0;
    for (let a = 0; a < 4; ++a) for (let b = 0; b < 4; ++b) e += v[a] * m[a][b] * v[b];
    return e;
}

function babylonShader(h, [x, y, z]) {
    const terms = [[h.l00, 1], [h.l1_1, y], [h.l10, z], [h.l11, x], [h.l2_2, y * x], [h.l2_1, y * z],
        [h.l20, 3.0 * z * z - 1.0], [h.l21, z * x], [h.l22, x * x - y * y]];
    const out = [0, 0, 0];
    for (const [v, p] of terms) { out[0] += v.x * p; out[1] += v.y * p; out[2] += v.z * p; }
    return out;
}

for (const window of [[], ["--window", "hann"]]) {
    const label = window.length ? window.join(" ") : "no window";
    test(`shproject ${label}: threejs, gltf and babylon documents decode to the json matrices' E`, { skip }, () => {
        const doc = JSON.parse(run(window));
        const ns = normals(100);
        const ref = ns.map((n) => ["r", "g", "b"].map((c) => quadric(doc.matrices[c], n)));
        const maxE = Math.max(...ref.flat().map(Math.abs));

        const three = JSON.parse(run([...window, "--format", "threejs"]));
        assert.equal(three.profile, "threejs");
        const sh3 = new THREE.SphericalHarmonics3().fromArray(three.data);
        let worst3 = 0;
        ns.forEach((n, k) => {
            const e = sh3.getIrradianceAt(new THREE.Vector3(...n), new THREE.Vector3());
            worst3 = Math.max(worst3, Math.abs(e.x - ref[k][0]), Math.abs(e.y - ref[k][1]), Math.abs(e.z - ref[k][2]));
        });

        const gltf = JSON.parse(run([...window, "--format", "gltf"])).data;
        const g = BSP.SphericalHarmonics.FromArray(gltf.irradianceCoefficients);
        g.scaleInPlace(gltf.intensity);
        g.convertIrradianceToLambertianRadiance();
        const gpre = BSP.SphericalPolynomial.FromHarmonics(g).preScaledHarmonics;

        const bab = JSON.parse(run([...window, "--format", "babylon"])).data;
        const bpre = BSP.SphericalPolynomial.FromHarmonics(BSP.SphericalHarmonics.FromArray(bab)).preScaledHarmonics;
        let worstG = 0, worstB = 0;
        ns.forEach((n, k) => {
            const eg = babylonShader(gpre, n);
            const eb = babylonShader(bpre, [-n[0], n[1], n[2]]);
            for (let c = 0; c < 3; ++c) {
                worstG = Math.max(worstG, Math.abs(eg[c] * Math.PI - ref[k][c]));
                worstB = Math.max(worstB, Math.abs(eb[c] * Math.PI - ref[k][c]));
            }
        });
        console.log(`shproject ${label}: max|E| ${maxE.toPrecision(4)}; three.js ${(worst3 / maxE).toExponential(2)}, ` +
            `Babylon gltf ${(worstG / maxE).toExponential(2)}, babylon ${(worstB / maxE).toExponential(2)} (relative to max|E|)`);
        assert.ok(worst3 <= kSixDigitTol * maxE, `three.js ${worst3}`);
        assert.ok(worstG <= kDoubleTol * maxE, `Babylon gltf ${worstG}`);
        assert.ok(worstB <= kDoubleTol * maxE, `babylon ${worstB}`);
    });
}
