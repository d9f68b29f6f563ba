// SPDX-License-Identifier: Apache-2.0
// docs/profiles.md#engine-mappings: without --latlong-convention, `shproject --format threejs`
// and `--format babylon` read a lat-long file as the engine's own code reads the same file.
// The test writes .hdr maps (a sky gradient and one bright Gaussian spot, at several places) into
// a temporary folder and compares E(n) from shproject's profile with E(n) from the engine's reading:
// - Babylon.js, all real code: RGBE_ReadPixels -> PanoramaToCubeMapTools.ConvertPanoramaToCubemap
//   -> CubeMapToSphericalPolynomialTools.ConvertCubeMapToSphericalPolynomial, as HDRCubeTexture
//   does, evaluated through preScaledHarmonics in Babylon's frame;
// - three.js: HDRLoader.parse (real), its texture upload (flipY: true puts the file's first row at
//   v = 1) and the shader function equirectUv (the installed shader text is checked to be the one
//   inverted here), projected with three's own SphericalHarmonics3.getBasisAt and evaluated with
//   getIrradianceAt.
// A control run with the other convention must be far off, so that the test can fail.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { importPackage, computeEnvironmentIrradiance } from "./fixture.mjs";

const bin = process.env.PROBE_SHPROJECT;
const { module: THREE, skip: threeSkip } = await importPackage("three");
const { module: HDRL, skip: hdrSkip } = await importPackage("three/examples/jsm/loaders/HDRLoader.js");
const { module: BHDR, skip: b1 } = await importPackage("@babylonjs/core/Misc/HighDynamicRange/hdr.js");
const { module: BP2C, skip: b2 } = await importPackage("@babylonjs/core/Misc/HighDynamicRange/panoramaToCubemap.js");
const { module: BC2S, skip: b3 } = await importPackage(
    "@babylonjs/core/Misc/HighDynamicRange/cubemapToSphericalPolynomial.js");
const { module: BSP, skip: b4 } = await importPackage("@babylonjs/core/Maths/sphericalPolynomial.js");
let skip = threeSkip ?? hdrSkip ?? b1 ?? b2 ?? b3 ?? b4;
if (!skip && !(bin && existsSync(bin))) skip = `PROBE-SKIP: shproject not found (PROBE_SHPROJECT='${bin ?? ""}')`;
if (skip) console.log(skip);

const W = 512, H = 256;
// Spot centres (column, row) of the 512x256 maps: mid-image, near the top, near the seam, low.
const kSpots = [[100, 70], [256, 128], [400, 20], [30, 200]];

// A lat-long float image, rows top to bottom: 0.2 + 0.3 (1 - row/H) everywhere plus a Gaussian
// spot (sigma 6 texels, peak 300), red > green > blue.
function makeImage(ci, cj) {
    const px = new Float32Array(W * H * 3);
    for (let j = 0; j < H; ++j)
        for (let i = 0; i < W; ++i) {
            const s = 300 * Math.exp(-((i - ci) ** 2 + (j - cj) ** 2) / 72);
            const base = 0.2 + 0.3 * (1 - j / H);
            const k = (j * W + i) * 3;
            px[k] = base + s;
            px[k + 1] = base + 0.5 * s;
            px[k + 2] = base + 0.25 * s;
        }
    return px;
}

// Radiance .hdr, flat (not run-length encoded) scanlines: every RGBE reader reads those.
function writeHdr(path, px) {
    const head = Buffer.from(`#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y ${H} +X ${W}\n`, "latin1");
    const body = Buffer.alloc(W * H * 4);
    for (let k = 0; k < W * H; ++k) {
        const r = px[3 * k], g = px[3 * k + 1], b = px[3 * k + 2];
        const m = Math.max(r, g, b);
        if (m < 1e-32) continue;
        const e = Math.floor(Math.log2(m)) + 1;  // m / 2^e in [0.5, 1)
        const f = 256 / 2 ** e;
        body[4 * k] = Math.min(255, Math.floor(r * f));
        body[4 * k + 1] = Math.min(255, Math.floor(g * f));
        body[4 * k + 2] = Math.min(255, Math.floor(b * f));
        body[4 * k + 3] = e + 128;
    }
    writeFileSync(path, Buffer.concat([head, body]));
}

// Normals on a 72 x 36 grid of the sphere.
function gridNormals() {
    const out = [];
    for (let a = 0; a < 72; ++a)
        for (let b = 0; b < 36; ++b) {
            const th = Math.PI * (b + 0.5) / 36, ph = 2 * Math.PI * a / 72;
            out.push([Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)]);
        }
    return out;
}

// max |E_a - E_b| / max |E_a| over the normals and the three channels.
function relativeError(ea, eb) {
    let worst = 0, peak = 0;
    ea.forEach((e, k) => {
        for (let c = 0; c < 3; ++c) {
            worst = Math.max(worst, Math.abs(e[c] - eb[k][c]));
            peak = Math.max(peak, Math.abs(e[c]));
        }
    });
    return worst / peak;
}

function shproject(path, args) {
    return JSON.parse(execFileSync(bin, [path, ...args], { encoding: "utf8" }));
}


function babylonOwn(path) {
    const buf = readFileSync(path);
    const u8 = new Uint8Array(buf.buffer, buf.byteOffset, buf.length);
    const info = BHDR.RGBE_ReadHeader(u8);
    const data = BHDR.RGBE_ReadPixels(u8, info);
    // What HDRCubeTexture(url, scene, 512, ..., supersample = true) runs: GetCubeMapTextureData.
    const cube = BP2C.PanoramaToCubeMapTools.ConvertPanoramaToCubemap(data, info.width, info.height, 512, true);
    return BC2S.CubeMapToSphericalPolynomialTools.ConvertCubeMapToSphericalPolynomial(cube).preScaledHarmonics;
}

function babylonOurs(doc) {
    const sh = BSP.SphericalHarmonics.FromArray(doc.data);
    return BSP.SphericalPolynomial.FromHarmonics(sh).preScaledHarmonics;
}

// three.js's equirectUv (ShaderChunk common), inverted: the direction at texture (u, v).
const kEquirectUv = [
    "float u = atan( dir.z, dir.x ) * RECIPROCAL_PI2 + 0.5;",
    "float v = asin( clamp( dir.y, - 1.0, 1.0 ) ) * RECIPROCAL_PI + 0.5;",
];

// three.js's reading of the file: HDRLoader's texture, projected on three's SH basis with each
// texel's solid angle, as an SH of radiance.
function threeOwn(path) {
    const buf = readFileSync(path);
    const tex = new HDRL.HDRLoader().setDataType(THREE.FloatType).parse(buf.buffer.slice(buf.byteOffset,
                                                                                          buf.byteOffset + buf.length));
    assert.equal(tex.flipY, true, "HDRLoader's flipY changed: the row order below is no longer three's");
    const sh = new THREE.SphericalHarmonics3();
    const basis = new Array(9).fill(0);
    const dir = new THREE.Vector3();
    for (let r = 0; r < tex.height; ++r) {
        // flipY: the first row of the data is uploaded last, at the top: v = 1 - (r + 0.5) / H.
        const vHi = 1 - r / tex.height, vLo = 1 - (r + 1) / tex.height;
        const v = 0.5 * (vHi + vLo);
        const lat = (v - 0.5) * Math.PI;  // asin(dir.y) = (v - 0.5) pi
        const band = (Math.sin((vHi - 0.5) * Math.PI) - Math.sin((vLo - 0.5) * Math.PI)) * (2 * Math.PI / tex.width);
        for (let i = 0; i < tex.width; ++i) {
            const lon = ((i + 0.5) / tex.width - 0.5) * 2 * Math.PI;  // atan(dir.z, dir.x)
            dir.set(Math.cos(lat) * Math.cos(lon), Math.sin(lat), Math.cos(lat) * Math.sin(lon));
            THREE.SphericalHarmonics3.getBasisAt(dir, basis);
            const k = (r * tex.width + i) * 4;
            for (let c = 0; c < 9; ++c) {
                sh.coefficients[c].x += basis[c] * tex.data[k] * band;
                sh.coefficients[c].y += basis[c] * tex.data[k + 1] * band;
                sh.coefficients[c].z += basis[c] * tex.data[k + 2] * band;
            }
        }
    }
    return sh;
}

function threeIrradiance(sh, normals) {
    const n = new THREE.Vector3(), out = new THREE.Vector3();
    return normals.map(([x, y, z]) => {
        sh.getIrradianceAt(n.set(x, y, z), out);
        return [out.x, out.y, out.z];
    });
}

let dir;
test.before(() => { if (!skip) dir = mkdtempSync(join(tmpdir(), "probe-mapping-")); });
test.after(() => { if (dir) rmSync(dir, { recursive: true, force: true }); });

test("three.js's shader still maps directions as inverted here", { skip }, () => {
    const chunk = THREE.ShaderChunk.common;
    for (const line of kEquirectUv) assert.ok(chunk.includes(line), `equirectUv changed: '${line}' not found`);
});

test("--format threejs reads a lat-long as three.js does", { skip }, () => {
    const normals = gridNormals();
    const worst = { own: 0, control: 0 };
    kSpots.forEach(([ci, cj], k) => {
        const path = join(dir, `spot${k}.hdr`);
        writeHdr(path, makeImage(ci, cj));
        const engine = threeIrradiance(threeOwn(path), normals);
        const doc = shproject(path, ["--format", "threejs"]);
        assert.equal(doc.input.latlongConvention, "gltf");
        assert.equal(doc.input.latlongSource, "engine");
        // HDRLoader decodes RGBE as m 2^(e-128) / 255 where Ward's rgbe2float (libprobe, OpenImageIO,
        // Babylon) divides by 256: three.js sees every .hdr 256/255 times as bright.
        const ours = threeIrradiance(new THREE.SphericalHarmonics3().fromArray(doc.data.map((x) => x * 256 / 255)),
                                     normals);
        const other = shproject(path, ["--format", "threejs", "--latlong-convention", "openexr"]);
        assert.equal(other.input.latlongSource, "option");
        const control = threeIrradiance(new THREE.SphericalHarmonics3().fromArray(other.data), normals);
        const e = relativeError(engine, ours), c = relativeError(engine, control);
        console.log(`three.js, spot at (${ci}, ${cj}): ours ${e.toExponential(2)}, openexr ${c.toFixed(3)} max|E|`);
        worst.own = Math.max(worst.own, e);
        worst.control = Math.max(worst.control, c);
    });
    // Both sides read the same texels over the same cells; what remains is the basis integrated
    // exactly over each cell (shproject) against its value at the cell centre (here), and float32.
    assert.ok(worst.own <= 1e-4, `three.js reading: ${worst.own}`);
    assert.ok(worst.control >= 0.5, `the openexr control is close to three.js's reading: ${worst.control}`);
});

test("--format babylon reads a lat-long as Babylon.js's HDRCubeTexture does", { skip }, () => {
    const normals = gridNormals();
    const worst = { own: 0, control: 0 };
    kSpots.forEach(([ci, cj], k) => {
        const path = join(dir, `spot${k}.hdr`);
        writeHdr(path, makeImage(ci, cj));
        const pre = babylonOwn(path);
        const engine = normals.map((n) => computeEnvironmentIrradiance(pre, n));
        const doc = shproject(path, ["--format", "babylon"]);
        assert.equal(doc.input.latlongSource, "engine");
        const oursPre = babylonOurs(doc);
        const ours = normals.map((n) => computeEnvironmentIrradiance(oursPre, n));
        const other = babylonOurs(shproject(path, ["--format", "babylon", "--latlong-convention", "gltf"]));
        const control = normals.map((n) => computeEnvironmentIrradiance(other, n));
        const e = relativeError(engine, ours), c = relativeError(engine, control);
        console.log(`Babylon, spot at (${ci}, ${cj}): ours ${e.toFixed(4)}, gltf ${c.toFixed(3)} max|E|`);
        worst.own = Math.max(worst.own, e);
        worst.control = Math.max(worst.control, c);
    });
    // Babylon resamples the panorama to the cube by nearest texel, with its sample of column i at
    // u = i/W and of row j at v = (j + 1)/H (half a texel from the texel centres probe integrates
    // over), clamping the last column: docs/profiles.md#engine-mappings bounds what that costs.
    assert.ok(worst.own <= 0.03, `Babylon reading: ${worst.own}`);
    assert.ok(worst.control >= 0.3, `the gltf control is close to Babylon's reading: ${worst.control}`);
});
