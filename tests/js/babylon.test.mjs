// SPDX-License-Identifier: Apache-2.0
// `shproject --format gltf` and `--format babylon` read by the real Babylon.js (@babylonjs/core):
// - gltf: EXT_lights_image_based irradianceCoefficients as Babylon's glTF loader reads them,
//   SphericalHarmonics.FromArray -> scaleInPlace(intensity) -> convertIrradianceToLambertianRadiance
//   -> SphericalPolynomial.FromHarmonics -> preScaledHarmonics (preScaleForRendering), evaluated
//   as harmonicsFunctions.fx evaluates it: E/pi at the glTF normal;
// - babylon: SphericalHarmonics.FromArray(data) used through the SPHERICAL_HARMONICS path
//   (preScaledHarmonics) in Babylon's default left-handed scene, whose normal is the glTF normal
//   with x negated: E/pi.
import { test } from "node:test";
import assert from "node:assert/strict";
import { loadFixture, importPackage, maxAbs, computeEnvironmentIrradiance } from "./fixture.mjs";

// Babylon computes in JS doubles with exact Math.sqrt constants; the remaining error is double
// rounding (~1e-15 relative), so 1e-12 of max|E| is tight yet never trips on rounding.
const kDoubleTol = 1e-12;

const { fixture, skip: fixtureSkip } = loadFixture();
const { module: BSP, skip: importSkip } = await importPackage("@babylonjs/core/Maths/sphericalPolynomial.js");
const { module: BSH, skip: shaderSkip } = await importPackage("@babylonjs/core/Shaders/ShadersInclude/harmonicsFunctions.js");
const skip = importSkip ?? shaderSkip ?? fixtureSkip;
if (skip) console.log(skip);

// computeEnvironmentIrradiance, SPHERICAL_HARMONICS branch, as fixture.mjs transcribes it; the
// first test checks that the installed Babylon still has exactly this text.
const kShaderPolynomial = [
    "vec3 computeEnvironmentIrradiance(vec3 normal) {return vSphericalL00",
    "+ vSphericalL1_1*(normal.y)",
    "+ vSphericalL10*(normal.z)",
    "+ vSphericalL11*(normal.x)",
    "+ vSphericalL2_2*(normal.y*normal.x)",
    "+ vSphericalL2_1*(normal.y*normal.z)",
    "+ vSphericalL20*((3.0*normal.z*normal.z)-1.0)",
    "+ vSphericalL21*(normal.z*normal.x)",
    "+ vSphericalL22*(normal.x*normal.x-(normal.y*normal.y));}",
].join("\n");

function worstError(harmonics, frame) {
    let worst = 0;
    fixture.normals.forEach((n, k) => {
        const nb = frame === "left-handed" ? [-n[0], n[1], n[2]] : n;
        const e = computeEnvironmentIrradiance(harmonics, nb);
        const ref = fixture.irradiance[k];
        for (let c = 0; c < 3; ++c) worst = Math.max(worst, Math.abs(e[c] * Math.PI - ref[c]));
    });
    return worst;
}

test("Babylon's shader still evaluates the polynomial transcribed here", { skip }, () => {
    const shader = BSH.harmonicsFunctions.shader;
    assert.ok(shader.includes(kShaderPolynomial), "harmonicsFunctions.fx changed: update computeEnvironmentIrradiance");
});

test("gltf profile read by Babylon (EXT_lights_image_based path) gives E/pi", { skip }, () => {
    const light = fixture.profiles.gltf;
    assert.deepEqual(light.rotation, [0, 0, 0, 1]);
    const sh = BSP.SphericalHarmonics.FromArray(light.irradianceCoefficients);
    sh.scaleInPlace(light.intensity);
    sh.convertIrradianceToLambertianRadiance();
    const polynomial = BSP.SphericalPolynomial.FromHarmonics(sh);
    const pre = polynomial.preScaledHarmonics;
    assert.equal(pre.preScaled, true);
    const maxE = maxAbs(fixture.irradiance);
    const worst = worstError(pre, "gltf");
    console.log(`Babylon gltf: max |pi*out - E| = ${worst.toExponential(3)} = ${(worst / maxE).toExponential(3)} max|E|`);
    assert.ok(worst <= kDoubleTol * maxE, `max |dE| ${worst} > ${kDoubleTol} * ${maxE}`);
});

test("babylon profile through preScaledHarmonics in the left-handed frame gives E/pi", { skip }, () => {
    const sh = BSP.SphericalHarmonics.FromArray(fixture.profiles.babylon);
    const pre = BSP.SphericalPolynomial.FromHarmonics(sh).preScaledHarmonics;
    const maxE = maxAbs(fixture.irradiance);
    const worst = worstError(pre, "left-handed");
    console.log(`Babylon babylon: max |pi*out - E| = ${worst.toExponential(3)} = ${(worst / maxE).toExponential(3)} max|E|`);
    assert.ok(worst <= kDoubleTol * maxE, `max |dE| ${worst} > ${kDoubleTol} * ${maxE}`);
    // and the same data is not right-handed: evaluating at the glTF normal is off
    assert.ok(worstError(pre, "gltf") > 1e3 * kDoubleTol * maxE);
});
