// SPDX-License-Identifier: Apache-2.0
// docs/profiles.md#the-sun: the `sun` member of shproject's engine profiles (--extract-sun) read
// by the engines themselves, on the real shproject ($PROBE_SHPROJECT) and a real map with a sun
// ($PROBE_SUN_INPUT, a .hdr):
// - gltf: the KHR_lights_punctual light and node, put in a glTF, pass Khronos glTF-Validator and,
//   loaded by three.js's GLTFLoader, give a DirectionalLight that shines along the JSON document's
//   `sun.direction` with its colour and intensity;
// - threejs: a three.js DirectionalLight built from `position`/`target` shines along it;
// - babylon: a Babylon.js DirectionalLight (NullEngine scene) built from the member shines along
//   it in Babylon's left-handed frame, and toward the brightest texel of Babylon's own cube of
//   the same .hdr (HDRCubeTexture's reading).
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, readFileSync } from "node:fs";
import { importPackage } from "./fixture.mjs";

const bin = process.env.PROBE_SHPROJECT;
const input = process.env.PROBE_SUN_INPUT;
const imports = {};
let skip;
for (const [name, spec] of [["three", "three"], ["gltf", "three/examples/jsm/loaders/GLTFLoader.js"],
    ["validator", "gltf-validator"], ["babylon", "@babylonjs/core"],
    ["hdr", "@babylonjs/core/Misc/HighDynamicRange/hdr.js"],
    ["p2c", "@babylonjs/core/Misc/HighDynamicRange/panoramaToCubemap.js"]]) {
    const r = await importPackage(spec);
    if (r.skip) { skip ??= r.skip; continue; }
    imports[name] = r.module;
}
for (const [what, p] of [["shproject", bin], ["input map", input]])
    if (!skip && !(p && existsSync(p))) skip = `PROBE-SKIP: ${what} not found ('${p ?? ""}')`;
if (skip) console.log(skip);

const shproject = (...args) => JSON.parse(execFileSync(bin, [input, "--extract-sun", ...args], { encoding: "utf8" }));
const angleDeg = (a, b) => {
    const dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    const la = Math.hypot(...a), lb = Math.hypot(...b);
    return Math.acos(Math.min(1, Math.max(-1, dot / (la * lb)))) * 180 / Math.PI;
};
const kDeg = 1e-6;  // double rounding of a rotation

test("gltf: the KHR_lights_punctual sun passes glTF-Validator and three.js's GLTFLoader shines along sun.direction", { skip }, async () => {
    const ref = shproject().sun;
    const sun = shproject("--format", "gltf").sun;
    const gltf = {
        asset: { version: "2.0" }, extensionsUsed: ["KHR_lights_punctual"],
        extensions: { KHR_lights_punctual: sun.KHR_lights_punctual }, nodes: [sun.node], scenes: [{ nodes: [0] }], scene: 0,
    };
    const bytes = new TextEncoder().encode(JSON.stringify(gltf));
    const report = await imports.validator.validateBytes(bytes, { uri: "sun.gltf" });
    assert.equal(report.issues.numErrors, 0, JSON.stringify(report.issues.messages.slice(0, 5)));
    const THREE = imports.three;
    const loaded = await new Promise((resolve, reject) =>
        new imports.gltf.GLTFLoader().parse(JSON.stringify(gltf), "", resolve, reject));
    let light;
    loaded.scene.traverse((o) => { if (o.isDirectionalLight) light = o; });
    assert.ok(light, "no DirectionalLight in three's scene");
    loaded.scene.updateMatrixWorld(true);
    const from = light.getWorldPosition(new THREE.Vector3()), to = light.target.getWorldPosition(new THREE.Vector3());
    const dir = to.sub(from).toArray();
    const err = angleDeg(dir, ref.direction);
    console.log(`three.js GLTFLoader: light direction off by ${err.toExponential(2)} degrees`);
    assert.ok(err <= kDeg, `${err}`);
    assert.ok(Math.abs(light.intensity - ref.intensity) <= 1e-12 * ref.intensity);
    assert.deepEqual(light.color.toArray().map((v) => Math.fround(v)), ref.color.map((v) => Math.fround(v)));
});

test("threejs: a DirectionalLight from position and target shines along sun.direction", { skip }, () => {
    const ref = shproject().sun;
    const sun = shproject("--format", "threejs").sun;
    const THREE = imports.three;
    const light = new THREE.DirectionalLight(new THREE.Color(...sun.color), sun.intensity);
    light.position.fromArray(sun.position);
    light.target.position.fromArray(sun.target);
    light.updateMatrixWorld(true);
    light.target.updateMatrixWorld(true);
    const dir = light.target.getWorldPosition(new THREE.Vector3()).sub(light.getWorldPosition(new THREE.Vector3()));
    assert.ok(angleDeg(dir.toArray(), ref.direction) <= kDeg);
    assert.equal(light.intensity, ref.intensity);
});

test("babylon: a DirectionalLight shines along the sun in Babylon's frame, toward the brightest texel of its own cube of the map", { skip }, () => {
    const B = imports.babylon;
    const scene = new B.Scene(new B.NullEngine());
    // With the map read as glTF reads it, Babylon's frame is the glTF frame with x negated.
    const ref = shproject("--latlong-convention", "gltf").sun;
    const plain = shproject("--format", "babylon", "--latlong-convention", "gltf").sun;
    const l1 = new B.DirectionalLight("sun", B.Vector3.FromArray(plain.direction), scene);
    assert.ok(angleDeg(l1.direction.asArray(), [-ref.direction[0], ref.direction[1], ref.direction[2]]) <= kDeg);
    // By default the babylon profile reads the map as HDRCubeTexture does: compare with the
    // brightest texel of Babylon's own cube of the .hdr, in its cube frame (the FileFaces of
    // CubeMapToSphericalPolynomialTools: normal, file x and file y axes per face).
    const sun = shproject("--format", "babylon").sun;
    const light = new B.DirectionalLight("sun2", B.Vector3.FromArray(sun.direction), scene);
    const buf = readFileSync(input);
    const u8 = new Uint8Array(buf.buffer, buf.byteOffset, buf.length);
    const info = imports.hdr.RGBE_ReadHeader(u8);
    const n = 256;
    const cube = imports.p2c.PanoramaToCubeMapTools.ConvertPanoramaToCubemap(imports.hdr.RGBE_ReadPixels(u8, info),
                                                                               info.width, info.height, n, true);
    const faces = [["right", [1, 0, 0], [0, 0, -1], [0, -1, 0]], ["left", [-1, 0, 0], [0, 0, 1], [0, -1, 0]],
                   ["up", [0, 1, 0], [1, 0, 0], [0, 0, 1]], ["down", [0, -1, 0], [1, 0, 0], [0, 0, -1]],
                   ["front", [0, 0, 1], [1, 0, 0], [0, -1, 0]], ["back", [0, 0, -1], [-1, 0, 0], [0, -1, 0]]];
    let best = -1, toSun;
    for (const [name, nrm, fx, fy] of faces) {
        const data = cube[name];
        for (let t = 0; t < n * n; ++t)
            if (data[3 * t] > best) {
                best = data[3 * t];
                const u = (2 * (t % n) + 1) / n - 1, v = (2 * Math.floor(t / n) + 1) / n - 1;
                toSun = [0, 1, 2].map((c) => nrm[c] + u * fx[c] + v * fy[c]);
            }
    }
    const err = angleDeg(light.direction.asArray(), toSun.map((x) => -x));
    console.log(`Babylon: light direction vs its own cube's brightest texel: ${err.toFixed(3)} degrees`);
    // Bound: the brightest texel lies somewhere on the disc (its angular radius), give or take one
    // texel of the map (Babylon's half-texel sampling offsets: docs/profiles.md#engine-mappings).
    const bound = ref.angular_radius_deg + 180 / info.height;
    assert.ok(err <= bound, `${err} > ${bound}`);
    // and the same light with the glTF reading is far off
    assert.ok(angleDeg(l1.direction.asArray(), toSun.map((x) => -x)) >= 10);
});
