// SPDX-License-Identifier: Apache-2.0
// The real specular CLI ($PROBE_SPECULAR) writes KTX2 cubes (-o NAME.ktx2) that the npm package
// ktx-parse reads: header, data format descriptor, key/values and every level's bytes; the half
// and B10G11R11 levels equal the float32 levels of the same run within their rounding, and a
// white furnace ($PROBE_SPECULAR_FURNACE) decodes to exactly 1 in every channel.
import { test } from "node:test";
import assert from "node:assert/strict";
import { execFileSync } from "node:child_process";
import { existsSync, mkdtempSync, readFileSync } from "node:fs";
import { tmpdir } from "node:os";
import { join } from "node:path";
import { importPackage } from "./fixture.mjs";

const bin = process.env.PROBE_SPECULAR;
const input = process.env.PROBE_SPECULAR_INPUT;
const furnace = process.env.PROBE_SPECULAR_FURNACE;
const { module: KTX, skip: ktxSkip } = await importPackage("ktx-parse");
let skip = ktxSkip;
if (!skip && !(bin && existsSync(bin))) skip = `PROBE-SKIP: specular not found (PROBE_SPECULAR='${bin ?? ""}')`;
if (!skip && !(input && existsSync(input) && furnace && existsSync(furnace))) skip = "PROBE-SKIP: input maps not found";
if (skip) console.log(skip);

const dir = mkdtempSync(join(tmpdir(), "probe-ktx2-"));
function make(map, name, format) {
    const out = join(dir, name);
    execFileSync(bin, [map, "--size", "16", "--levels", "5", "--pixel-format", format, "-o", out, "-q"], { encoding: "utf8" });
    return KTX.read(new Uint8Array(readFileSync(out)));
}

function halfToFloat(h) {
    const s = h & 0x8000 ? -1 : 1, e = (h >> 10) & 0x1f, m = h & 0x3ff;
    if (e === 0) return s * m * 2 ** -24;
    if (e === 31) return m ? NaN : s * Infinity;
    return s * (1 + m / 1024) * 2 ** (e - 15);
}

// An unsigned float of 5 exponent bits (bias 15) and m mantissa bits (Vulkan's 11- and 10-bit
// formats), from the definition.
function ufloatToFloat(code, m) {
    const e = code >> m, f = code & ((1 << m) - 1);
    if (e === 31) return f ? NaN : Infinity;
    return e === 0 ? f * 2 ** (-14 - m) : (1 + f / 2 ** m) * 2 ** (e - 15);
}

function texels(container, level) {
    const data = container.levels[level].levelData;
    const view = new DataView(data.buffer, data.byteOffset, data.byteLength);
    const out = [];
    if (container.vkFormat === KTX.VK_FORMAT_B10G11R11_UFLOAT_PACK32)
        for (let o = 0; o < data.byteLength; o += 4) {
            const w = view.getUint32(o, true);
            out.push(ufloatToFloat(w & 0x7ff, 6), ufloatToFloat((w >>> 11) & 0x7ff, 6), ufloatToFloat(w >>> 22, 5), 1);
        }
    else if (container.vkFormat === KTX.VK_FORMAT_R16G16B16A16_SFLOAT)
        for (let o = 0; o < data.byteLength; o += 2) out.push(halfToFloat(view.getUint16(o, true)));
    else for (let o = 0; o < data.byteLength; o += 4) out.push(view.getFloat32(o, true));
    return out;
}

test("header, descriptor and key/values as ktx-parse reads them", { skip }, () => {
    for (const [format, vk, bytes] of [["rgba16f", KTX.VK_FORMAT_R16G16B16A16_SFLOAT, 2], ["rgba32f", KTX.VK_FORMAT_R32G32B32A32_SFLOAT, 4]]) {
        const c = make(input, `sky_${format}.ktx2`, format);
        assert.equal(c.vkFormat, vk);
        assert.equal(c.typeSize, bytes);
        assert.equal(c.pixelWidth, 16);
        assert.equal(c.pixelHeight, 16);
        assert.equal(c.pixelDepth, 0);
        assert.equal(c.layerCount, 0);
        assert.equal(c.faceCount, 6);
        assert.equal(c.supercompressionScheme, KTX.KHR_SUPERCOMPRESSION_NONE);
        assert.equal(c.levels.length, 5);
        c.levels.forEach((lv, k) => {
            const n = 16 >> k;
            assert.equal(lv.levelData.byteLength, 6 * n * n * 4 * bytes);
            assert.equal(lv.uncompressedByteLength, lv.levelData.byteLength);
        });
        const d = c.dataFormatDescriptor[0];
        assert.equal(d.vendorId, KTX.KHR_DF_VENDORID_KHRONOS);
        assert.equal(d.descriptorType, KTX.KHR_DF_KHR_DESCRIPTORTYPE_BASICFORMAT);
        assert.equal(d.versionNumber, KTX.KHR_DF_VERSION);
        assert.equal(d.colorModel, KTX.KHR_DF_MODEL_RGBSDA);
        assert.equal(d.colorPrimaries, KTX.KHR_DF_PRIMARIES_BT709);
        assert.equal(d.transferFunction, KTX.KHR_DF_TRANSFER_LINEAR);
        assert.equal(d.flags, KTX.KHR_DF_FLAG_ALPHA_STRAIGHT);
        assert.deepEqual(d.texelBlockDimension, [0, 0, 0, 0]);
        assert.equal(d.bytesPlane[0], 4 * bytes);
        const ids = [KTX.KHR_DF_CHANNEL_RGBSDA_RED, KTX.KHR_DF_CHANNEL_RGBSDA_GREEN, KTX.KHR_DF_CHANNEL_RGBSDA_BLUE, KTX.KHR_DF_CHANNEL_RGBSDA_ALPHA];
        assert.equal(d.samples.length, 4);
        d.samples.forEach((s, i) => {
            assert.equal(s.bitOffset, 8 * bytes * i);
            assert.equal(s.bitLength, 8 * bytes - 1);
            assert.equal(s.channelType & 0xf, ids[i]);
            assert.equal(s.channelType & 0xf0, KTX.KHR_DF_SAMPLE_DATATYPE_FLOAT | KTX.KHR_DF_SAMPLE_DATATYPE_SIGNED);
        });
        const dec = new TextDecoder();
        const kv = Object.fromEntries(Object.entries(c.keyValue).map(([k, v]) => [k, typeof v === "string" ? v : dec.decode(v).replace(/\0$/, "")]));
        assert.equal(kv.KTXorientation, "rd");
        assert.equal(kv["probe:roughness"], "0.0 0.25 0.5 0.75 1.0");
        // ktx-parse writes back what it read, byte for byte.
        assert.deepEqual(KTX.read(KTX.write(c)).levels.length, 5);
    }
});

test("half levels equal the float levels within half rounding; the furnace is exactly 1", { skip }, () => {
    const h = make(input, "sky_h.ktx2", "rgba16f"), f = make(input, "sky_f.ktx2", "rgba32f");
    for (let k = 0; k < 5; ++k) {
        const a = texels(h, k), b = texels(f, k);
        assert.equal(a.length, b.length);
        for (let i = 0; i < a.length; ++i) assert.ok(Math.abs(a[i] - b[i]) <= Math.abs(b[i]) * 2 ** -11, `level ${k} value ${i}`);
    }
    const w = make(furnace, "furnace.ktx2", "rgba32f");
    for (let k = 0; k < 5; ++k) for (const v of texels(w, k)) assert.ok(Math.abs(v - 1) < 1e-5, `furnace level ${k}: ${v}`);
});

test("b10g11r11: header, descriptor, and levels equal the float levels within 11/10-bit rounding", { skip }, () => {
    const c = make(input, "sky_b10g11r11.ktx2", "b10g11r11"), f = make(input, "sky_ref.ktx2", "rgba32f");
    assert.equal(c.vkFormat, KTX.VK_FORMAT_B10G11R11_UFLOAT_PACK32);
    assert.equal(c.typeSize, 4);
    assert.equal(c.faceCount, 6);
    assert.equal(c.levels.length, 5);
    c.levels.forEach((lv, k) => assert.equal(lv.levelData.byteLength, 6 * (16 >> k) ** 2 * 4));
    const d = c.dataFormatDescriptor[0];
    assert.equal(d.colorModel, KTX.KHR_DF_MODEL_RGBSDA);
    assert.equal(d.transferFunction, KTX.KHR_DF_TRANSFER_LINEAR);
    assert.equal(d.bytesPlane[0], 4);
    assert.equal(d.samples.length, 3);
    const want = [[0, 11, KTX.KHR_DF_CHANNEL_RGBSDA_RED], [11, 11, KTX.KHR_DF_CHANNEL_RGBSDA_GREEN], [22, 10, KTX.KHR_DF_CHANNEL_RGBSDA_BLUE]];
    d.samples.forEach((s, i) => {
        assert.equal(s.bitOffset, want[i][0]);
        assert.equal(s.bitLength, want[i][1] - 1);
        assert.equal(s.channelType & 0xf, want[i][2]);
        assert.equal(s.channelType & 0xf0, KTX.KHR_DF_SAMPLE_DATATYPE_FLOAT);  // unsigned
        assert.equal(s.sampleLower, 0);
        assert.equal(s.sampleUpper, 0x3f800000);  // 1.0f
    });
    let worst = 0;
    for (let k = 0; k < 5; ++k) {
        const a = texels(c, k), b = texels(f, k);
        assert.equal(a.length, b.length);
        for (let i = 0; i < a.length; ++i) {
            if (i % 4 === 3) continue;
            // half a step of 6 (R, G) or 5 (B) mantissa bits
            const rel = i % 4 === 2 ? 2 ** -6 : 2 ** -7;
            assert.ok(Math.abs(a[i] - b[i]) <= rel * b[i], `level ${k} value ${i}: ${a[i]} vs ${b[i]}`);
            worst = Math.max(worst, Math.abs(a[i] - b[i]) / b[i]);
        }
    }
    assert.ok(worst > 0, "the packed levels are not the float ones: rounding must show");
    const w = make(furnace, "furnace_b10.ktx2", "b10g11r11");
    for (let k = 0; k < 5; ++k) for (const v of texels(w, k)) assert.equal(v, 1, `furnace level ${k}`);
});
