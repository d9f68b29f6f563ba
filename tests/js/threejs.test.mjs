// SPDX-License-Identifier: Apache-2.0
// `shproject --format threejs` read by the real three.js: SphericalHarmonics3.fromArray(data),
// then getIrradianceAt(n) must return E(n) (three.js evaluates irradiance with its 6-digit
// constants 0.886227, 0.511664, 0.429043, 0.743125, 0.247708, hence |dE| <= 1e-5 max|E|).
import { test } from "node:test";
import assert from "node:assert/strict";
import { loadFixture, importPackage, maxAbs } from "./fixture.mjs";

// three's constants are 6-significant-digit roundings (relative error <= ~6e-7 each, summed
// over 9 terms of size <= max|E|): 1e-5 of max|E| leaves margin yet catches any real mistake.
const kSixDigitTol = 1e-5;

const { fixture, skip: fixtureSkip } = loadFixture();
const { module: THREE, skip: importSkip } = await importPackage("three");
const skip = importSkip ?? fixtureSkip;
if (skip) console.log(skip);

test("three.js SphericalHarmonics3.getIrradianceAt returns E", { skip }, () => {
    const data = fixture.profiles.threejs;
    assert.equal(data.length, 27);
    const sh = new THREE.SphericalHarmonics3().fromArray(data);
    const maxE = maxAbs(fixture.irradiance);
    let worst = 0;
    fixture.normals.forEach((n, k) => {
        const e = sh.getIrradianceAt(new THREE.Vector3(n[0], n[1], n[2]), new THREE.Vector3());
        const ref = fixture.irradiance[k];
        worst = Math.max(worst, Math.abs(e.x - ref[0]), Math.abs(e.y - ref[1]), Math.abs(e.z - ref[2]));
    });
    console.log(`three.js: max |dE| = ${worst.toExponential(3)} = ${(worst / maxE).toExponential(3)} max|E| over ${fixture.normals.length} normals`);
    assert.ok(worst <= kSixDigitTol * maxE, `max |dE| ${worst} > ${kSixDigitTol} * ${maxE}`);
});

test("three.js LightProbe takes the same coefficients", { skip }, () => {
    const probe = new THREE.LightProbe(new THREE.SphericalHarmonics3().fromArray(fixture.profiles.threejs), 1);
    const back = probe.sh.toArray();
    assert.deepEqual(back, fixture.profiles.threejs);  // three stores doubles: exact
});
