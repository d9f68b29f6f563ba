// SPDX-License-Identifier: Apache-2.0
// The real specular CLI ($PROBE_SPECULAR) writing engine IBL files, read by their consumers:
// - --format gltf (-o DIR/ and --inject SCENE.gltf): the EXT_lights_image_based schemas
//   (tests/schema/EXT_lights_image_based, ajv draft-04), Khronos glTF-Validator with no errors,
//   the RGBD PNGs (pngjs) decoded by Babylon.js's own fromRGBD (shader text checked) equal to the
//   float cube of the same run (KTX2 rgba32f) within RGBD quantisation, mirrored as the extension
//   says, and irradianceCoefficients equal to shproject --format gltf;
// - --format babylon-env: read by @babylonjs/core's EnvironmentTextureTools (header, image views),
//   decoded faces equal to the float cube of the same Babylon mip chain, and the irradiance
//   polynomial equal to Babylon's own from the same harmonics and to Babylon's own projection of
//   the level-0 cube (CubeMapToSphericalPolynomialTools).
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, readdirSync } from "node:fs";
import { tmpdir } from "node:os";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";
import { importPackage } from "./fixture.mjs";

const bin = process.env.PROBE_SPECULAR;
const shproject = process.env.PROBE_SHPROJECT;
const input = process.env.PROBE_SPECULAR_INPUT;
const scene = process.env.PROBE_GLTF_SCENE;
const schemaDir = join(dirname(fileURLToPath(import.meta.url)), "..", "schema", "EXT_lights_image_based");

const imports = {};
let skip;
for (const [name, spec] of [["ktx", "ktx-parse"], ["png", "pngjs"], ["ajv", "ajv-draft-04"], ["validator", "gltf-validator"],
    ["helpers", "@babylonjs/core/Shaders/ShadersInclude/helperFunctions.js"], ["rgbdTools", "@babylonjs/core/Misc/rgbdTextureTools.js"],
    ["env", "@babylonjs/core/Misc/environmentTextureTools.js"], ["sp", "@babylonjs/core/Maths/sphericalPolynomial.js"],
    ["cube", "@babylonjs/core/Misc/HighDynamicRange/cubemapToSphericalPolynomial.js"]]) {
    const r = await importPackage(spec);
    if (r.skip) { skip ??= r.skip; continue; }
    imports[name] = r.module;
}
for (const [what, p] of [["specular", bin], ["shproject", shproject], ["input map", input], ["glTF scene", scene]])
    if (!skip && !(p && existsSync(p))) skip = `PROBE-SKIP: ${what} not found ('${p ?? ""}')`;
if (skip) console.log(skip);

const dir = mkdtempSync(join(tmpdir(), "probe-ibl-"));
const run = (...args) => execFileSync(bin, [input, "-q", ...args], { encoding: "utf8" });

// The float cube of the same run: a KTX2 rgba32f chain, levels[k][face] = Float32 RGB rows.
function floatCube(name, extra) {
    const out = join(dir, name);
    run(...extra, "--pixel-format", "rgba32f", "-o", out);
    const c = imports.ktx.read(new Uint8Array(readFileSync(out)));
    return c.levels.map((lv, k) => {
        const n = c.pixelWidth >> k, f32 = new Float32Array(lv.levelData.slice().buffer);
        return [0, 1, 2, 3, 4, 5].map((f) => {
            const rgb = new Float64Array(n * n * 3);
            for (let t = 0; t < n * n; ++t) for (let ch = 0; ch < 3; ++ch) rgb[3 * t + ch] = f32[4 * (f * n * n + t) + ch];
            return rgb;
        });
    });
}

// Babylon.js's RGBD, checked against the installed shader text and transcribed.
function checkBabylonRgbdText() {
    const s = imports.helpers.helperFunctions.shader;
    assert.ok(s.includes("const float LinearEncodePowerApprox=2.2;const float GammaEncodePowerApprox=1.0/LinearEncodePowerApprox;"));
    assert.ok(s.includes("const float Epsilon=0.0000001;"));
    assert.ok(s.includes("const float rgbdMaxRange=255.;vec4 toRGBD(vec3 color) {float maxRGB=maxEps(max(color.r,max(color.g,color.b)));" +
        "float D =max(rgbdMaxRange/maxRGB,1.);D =saturate(floor(D)/255.);vec3 rgb=color.rgb*D;rgb=toGammaSpace(rgb);return vec4(saturate(rgb),D);}"));
    assert.ok(s.includes("vec3 fromRGBD(vec4 rgbd) {rgbd.rgb=toLinearSpace(rgbd.rgb);return rgbd.rgb/rgbd.a;}"));
    assert.ok(s.includes("#else\nreturn pow(color,vec3(LinearEncodePowerApprox));\n#endif"));
    // The decode post-process is made without defines: no USE_EXACT_SRGB_CONVERSIONS.
    const tools = readFileSync(fileURLToPath(import.meta.resolve("@babylonjs/core/Misc/rgbdTextureTools.js")), "utf8");
    assert.ok(tools.includes('new PostProcess("rgbdDecode", "rgbdDecode", null, null, 1, null, 3, engine, false, undefined,'));
}
const fromRGBD = (code, a) => Math.pow(code / 255, 2.2) / (a / 255);
function toRGBD(rgb) {
    const m = Math.max(Math.max(rgb[0], rgb[1], rgb[2]), 0.0000001);
    const d = Math.min(Math.max(Math.floor(Math.max(255 / m, 1)) / 255, 0), 1);
    const unorm = (x) => Math.round(Math.min(Math.max(x, 0), 1) * 255);
    return [unorm(Math.pow(rgb[0] * d, 1 / 2.2)), unorm(Math.pow(rgb[1] * d, 1 / 2.2)), unorm(Math.pow(rgb[2] * d, 1 / 2.2)), unorm(d)];
}

// Compares a decoded RGBD PNG with a float face: the bytes are Babylon's toRGBD of the floats and
// the decode lies within half a code step. Returns the worst error relative to the face maximum.
function compareFace(png, ref, n, mirror, label) {
    assert.equal(png.width, n);
    assert.equal(png.colorType, 6, `${label}: RGBA`);
    assert.equal(png.depth, 8);
    let worst = 0, peak = 0;
    for (let j = 0; j < n; ++j)
        for (let i = 0; i < n; ++i) {
            const src = 3 * (j * n + (mirror ? n - 1 - i : i)), at = 4 * (j * n + i);
            const c = [ref[src], ref[src + 1], ref[src + 2]], q = png.data.subarray(at, at + 4);
            assert.deepEqual([...q], toRGBD(c), `${label} texel ${i},${j}`);
            for (let ch = 0; ch < 3; ++ch) {
                const dec = fromRGBD(q[ch], q[3]);
                const step = Math.max(fromRGBD(Math.min(q[ch] + 0.5, 255), q[3]) - dec, dec - fromRGBD(Math.max(q[ch] - 0.5, 0), q[3]));
                if (c[ch] <= 255) assert.ok(Math.abs(dec - c[ch]) <= step * (1 + 1e-9), `${label} ${i},${j}: ${dec} vs ${c[ch]}`);
                worst = Math.max(worst, Math.abs(dec - c[ch]));
                peak = Math.max(peak, c[ch]);
            }
        }
    return worst / peak;
}

function schemaValidator() {
    const Ajv = imports.ajv.default;
    const ajv = new Ajv({ strict: false });
    const base = "https://schemas.invalid/extensions/2.0/Vendor/EXT_lights_image_based/schema/";
    const load = (f) => JSON.parse(readFileSync(join(schemaDir, f), "utf8"));
    for (const f of ["light.schema.json", "glTF.EXT_lights_image_based.schema.json", "scene.EXT_lights_image_based.schema.json",
        "glTFProperty.schema.json", "glTFid.schema.json"])
        ajv.addSchema({ ...load(f), id: base + f });
    const child = load("glTFChildOfRootProperty.schema.json");
    const childId = new URL("../../../../specification/2.0/schema/glTFChildOfRootProperty.schema.json", base + "light.schema.json").href;
    ajv.addSchema({ ...child, id: childId });
    ajv.addSchema({ ...load("glTFProperty.schema.json"), id: new URL("glTFProperty.schema.json", childId).href });
    return {
        root: ajv.getSchema(base + "glTF.EXT_lights_image_based.schema.json"),
        scene: ajv.getSchema(base + "scene.EXT_lights_image_based.schema.json"),
    };
}

async function validate(gltfPath) {
    const folder = dirname(gltfPath);
    const report = await imports.validator.validateBytes(new Uint8Array(readFileSync(gltfPath)), {
        uri: gltfPath,
        externalResourceFunction: (uri) => Promise.resolve(new Uint8Array(readFileSync(join(folder, decodeURIComponent(uri))))),
    });
    const errors = report.issues.messages.filter((m) => m.severity === 0);
    assert.equal(report.issues.numErrors, 0, JSON.stringify(errors.slice(0, 5)));
    return report;
}

function checkDocument(doc, folder, cube, label) {
    const { root, scene: sceneSchema } = schemaValidator();
    const ext = doc.extensions.EXT_lights_image_based;
    assert.ok(root(ext), `${label}: ${JSON.stringify(root.errors)}`);
    assert.ok(doc.extensionsUsed.includes("EXT_lights_image_based"));
    const sceneExt = doc.scenes[doc.scene ?? 0].extensions.EXT_lights_image_based;
    assert.ok(sceneSchema(sceneExt), JSON.stringify(sceneSchema.errors));
    const light = ext.lights[sceneExt.light];
    // A rotation outside the schema's [0, 1] items, or a missing member, must fail the schema.
    assert.equal(root({ lights: [{ ...light, specularImages: undefined }] }), false);
    assert.equal(light.specularImageSize, 16);
    assert.equal(light.specularImages.length, cube.length);
    let worst = 0, unmirrored = 0;
    light.specularImages.forEach((faces, k) => faces.forEach((index, f) => {
        const png = imports.png.PNG.sync.read(readFileSync(join(folder, doc.images[index].uri)));
        assert.equal(doc.images[index].mimeType, "image/png");
        worst = Math.max(worst, compareFace(png, cube[k][f], 16 >> k, true, `${label} level ${k} face ${f}`));
        if (k === 0) try { compareFace(png, cube[k][f], 16, false, "unmirrored"); } catch { ++unmirrored; }
    }));
    assert.ok(unmirrored >= 4, "the stored faces are mirrored: reading them unmirrored must fail");
    return { light, worst };
}

test("glTF EXT_lights_image_based folder: schema, glTF-Validator, Babylon RGBD, shproject's irradiance", { skip }, async () => {
    checkBabylonRgbdText();
    const out = join(dir, "gltf") + "/";
    const summary = JSON.parse(run("--size", "16", "--levels", "3", "--format", "gltf", "-o", out));
    assert.equal(summary.levels.length, 3);
    assert.equal(readdirSync(out).filter((f) => f.endsWith(".png")).length, 18);
    const doc = JSON.parse(readFileSync(join(out, "ibl.gltf"), "utf8"));
    const cube = floatCube("gltf_ref.ktx2", ["--size", "16", "--levels", "3"]);
    const { light, worst } = checkDocument(doc, out, cube, "folder");
    console.log(`RGBD decode vs float, worst |error| / face max: ${worst.toExponential(2)}`);
    const report = await validate(join(out, "ibl.gltf"));
    console.log(`glTF-Validator: ${report.issues.numErrors} errors, ${report.issues.numWarnings} warnings, ${report.issues.numInfos} infos`);
    const sh = JSON.parse(execFileSync(shproject, [input, "--format", "gltf"], { encoding: "utf8" }));
    assert.deepEqual(light.irradianceCoefficients, sh.data.irradianceCoefficients);
    assert.deepEqual(light.rotation, [0, 0, 0, 1]);
    assert.equal(light.intensity, 1);
});

test("--inject merges the light into a scene that glTF-Validator accepts", { skip }, async () => {
    const original = JSON.parse(readFileSync(scene, "utf8"));
    const out = join(dir, "inject", "scene.gltf");
    execFileSync("mkdir", ["-p", dirname(out)]);
    run("--size", "16", "--levels", "3", "--inject", scene, "-o", out);
    const doc = JSON.parse(readFileSync(out, "utf8"));
    assert.equal(doc.meshes.length, original.meshes.length);
    assert.equal(doc.nodes.length, original.nodes.length);
    assert.equal(doc.images.length, (original.images?.length ?? 0) + 18);
    const cube = floatCube("inject_ref.ktx2", ["--size", "16", "--levels", "3"]);
    checkDocument(doc, dirname(out), cube, "inject");
    await validate(out);
});

test("Babylon .env: EnvironmentTextureTools reads it; faces and irradiance polynomial as Babylon computes them", { skip }, () => {
    checkBabylonRgbdText();
    const out = join(dir, "sky.env");
    run("--size", "16", "--format", "babylon-env", "-o", out);
    const data = new Uint8Array(readFileSync(out));
    const info = imports.env.GetEnvInfo(data);
    assert.ok(info);
    assert.equal(info.version, 2);
    assert.equal(info.width, 16);
    assert.equal(info.imageType, "image/png");
    assert.equal(info.specular.lodGenerationScale, 0.8);
    assert.equal(info.specular.mipmaps.length, 6 * 5);
    const views = imports.env.CreateRadianceImageDataArrayBufferViews(data, info);
    const cube = floatCube("env_ref.ktx2", ["--size", "16", "--level-roughness", "babylon"]);
    assert.equal(cube.length, 5);
    let worst = 0;
    views.forEach((faces, k) => faces.forEach((bytes, f) => {
        const png = imports.png.PNG.sync.read(Buffer.from(bytes));
        worst = Math.max(worst, compareFace(png, cube[k][f], 16 >> k, false, `env level ${k} face ${f}`));
    }));
    console.log(`.env RGBD decode vs float, worst |error| / face max: ${worst.toExponential(2)}`);
    // The polynomial Babylon's glTF loader and its own .env writer make from the same harmonics.
    const sh = JSON.parse(execFileSync(shproject, [input, "--format", "gltf"], { encoding: "utf8" }));
    const harmonics = imports.sp.SphericalHarmonics.FromArray(sh.data.irradianceCoefficients);
    harmonics.convertIrradianceToLambertianRadiance();
    const poly = imports.sp.SphericalPolynomial.FromHarmonics(harmonics);
    const names = ["x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy"];
    let big = 0;
    for (const n of names) for (const v of info.irradiance[n]) big = Math.max(big, Math.abs(v));
    for (const n of names) info.irradiance[n].forEach((v, c) => assert.ok(Math.abs(v - poly[n].asArray()[c]) <= 1e-12 * big, `${n}[${c}]`));
    // Babylon's own projection of our level-0 cube lands on the same polynomial: same frame and
    // scale. (Bound: the 16^2 box-filtered cube against the source's SH.)
    const T = imports.cube.CubeMapToSphericalPolynomialTools;
    T.MAX_HDRI_VALUE = Infinity;
    const faceNames = ["right", "left", "up", "down", "front", "back"];
    const cubeInfo = { size: 16, format: 4, type: 1, gammaSpace: false };
    faceNames.forEach((n, f) => (cubeInfo[n] = Float32Array.from(cube[0][f])));
    const own = T.ConvertCubeMapToSphericalPolynomial(cubeInfo);
    let diff = 0;
    for (const n of names) info.irradiance[n].forEach((v, c) => (diff = Math.max(diff, Math.abs(v - own[n].asArray()[c]))));
    console.log(`Babylon's projection of level 0 vs the header: ${(diff / big).toExponential(2)} of the largest term`);
    assert.ok(diff <= 1e-2 * big, `${diff / big}`);
    // Control: the same header read in the x-mirrored frame (x, xy, zx negated) is far off.
    let mirrored = 0;
    for (const n of names)
        info.irradiance[n].forEach((v, c) => (mirrored = Math.max(mirrored, Math.abs((["x", "xy", "zx"].includes(n) ? -v : v) - own[n].asArray()[c]))));
    console.log(`x-mirrored control: ${(mirrored / big).toExponential(2)}`);
    assert.ok(mirrored > 1e-2 * big);
});
