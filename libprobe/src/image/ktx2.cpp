// SPDX-License-Identifier: Apache-2.0
// KTX 2.0 cube maps (Khronos KTX File Format Specification 2.0; Khronos Data Format
// Specification 1.3 for the descriptor). docs/specular.md#ktx2.
#include <probe/ktx2.h>

#include <probe/image_io.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <glm/gtc/packing.hpp>

namespace probe {

namespace {

constexpr uint8_t kIdentifier[12] = {0xAB, 0x4B, 0x54, 0x58, 0x20, 0x32, 0x30, 0xBB, 0x0D, 0x0A, 0x1A, 0x0A};
constexpr uint32_t kVkR16G16B16A16Sfloat = 97;
constexpr uint32_t kVkR32G32B32A32Sfloat = 109;
constexpr uint32_t kVkB10G11R11UfloatPack32 = 122;
// Data Format Specification: KHR_DF_MODEL_RGBSDA, KHR_DF_PRIMARIES_BT709, KHR_DF_TRANSFER_LINEAR,
// channel ids R G B A = 0 1 2 15, qualifiers FLOAT (0x80) | SIGNED (0x40).
constexpr uint8_t kModelRgbsda = 1, kPrimariesBt709 = 1, kTransferLinear = 1;
constexpr uint8_t kChannelIds[4] = {0, 1, 2, 15};
constexpr uint8_t kFloat = 0x80, kFloatSigned = 0x80 | 0x40;
constexpr uint32_t kFloatMinus1 = 0xBF800000u, kFloatZero = 0, kFloatOne = 0x3F800000u;

uint32_t vkFormat(KtxPixelFormat f) {
    return f == KtxPixelFormat::Rgba16f   ? kVkR16G16B16A16Sfloat
           : f == KtxPixelFormat::Rgba32f ? kVkR32G32B32A32Sfloat
                                          : kVkB10G11R11UfloatPack32;
}
// Bytes per texel and the KTX2 typeSize (the channel size, or the packed word for PACK32).
size_t texelBytes(KtxPixelFormat f) { return f == KtxPixelFormat::Rgba16f ? 8 : f == KtxPixelFormat::Rgba32f ? 16 : 4; }
uint32_t typeSize(KtxPixelFormat f) { return f == KtxPixelFormat::Rgba16f ? 2 : 4; }

// The value of an unsigned float with a 5-bit exponent (bias 15) and m mantissa bits.
float unpackUfloat(uint32_t bits, int m) {
    const uint32_t e = bits >> m, f = bits & ((1u << m) - 1);
    if (e == 31) return f ? std::nanf("") : INFINITY;
    if (e == 0) return std::ldexp(float(f), -14 - m);
    return std::ldexp(float((1u << m) | f), int(e) - 15 - m);
}

void put32(std::vector<uint8_t>& b, uint32_t v) {
    for (int k = 0; k < 4; ++k) b.push_back(uint8_t(v >> (8 * k)));
}
void set32(std::vector<uint8_t>& b, size_t at, uint32_t v) {
    for (int k = 0; k < 4; ++k) b[at + k] = uint8_t(v >> (8 * k));
}
void set64(std::vector<uint8_t>& b, size_t at, uint64_t v) {
    for (int k = 0; k < 8; ++k) b[at + k] = uint8_t(v >> (8 * k));
}
uint32_t get32(const std::vector<uint8_t>& b, size_t at) {
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= uint32_t(b[at + k]) << (8 * k);
    return v;
}
uint64_t get64(const std::vector<uint8_t>& b, size_t at) { return get32(b, at) | (uint64_t(get32(b, at + 4)) << 32); }
void pad(std::vector<uint8_t>& b, size_t align) {
    while (b.size() % align) b.push_back(0);
}

struct DfdSample {
    uint32_t offset, length;  // bits; length stored as length - 1
    uint8_t channel, qualifiers;
    uint32_t lower, upper;
};

// The basic descriptor block: RGBSDA, BT.709, linear, straight alpha, one plane.
void putDfd(std::vector<uint8_t>& b, KtxPixelFormat f) {
    std::vector<DfdSample> samples;
    if (f == KtxPixelFormat::B10g11r11) {
        // Khronos Data Format Specification, B10G11R11_UFLOAT_PACK32: unsigned float, 0.0 .. 1.0.
        samples = {{0, 11, 0, kFloat, kFloatZero, kFloatOne},
                   {11, 11, 1, kFloat, kFloatZero, kFloatOne},
                   {22, 10, 2, kFloat, kFloatZero, kFloatOne}};
    } else {
        const uint32_t bits = typeSize(f) * 8;
        for (uint32_t c = 0; c < 4; ++c)
            samples.push_back({c * bits, bits, kChannelIds[c], kFloatSigned, kFloatMinus1, kFloatOne});
    }
    const uint32_t block = 24 + 16 * uint32_t(samples.size());
    put32(b, 4 + block);           // dfdTotalSize
    put32(b, 0);                   // vendorId 0 (Khronos), descriptorType 0 (basic)
    put32(b, 2u | (block << 16));  // versionNumber 2 (KDFS 1.3), descriptorBlockSize
    b.insert(b.end(), {kModelRgbsda, kPrimariesBt709, kTransferLinear, 0});  // flags 0: straight alpha
    b.insert(b.end(), {0, 0, 0, 0});                                         // texel block 1x1x1x1
    b.insert(b.end(), {uint8_t(texelBytes(f)), 0, 0, 0, 0, 0, 0, 0});        // bytesPlane0..7
    for (const DfdSample& s : samples) {
        put32(b, s.offset | ((s.length - 1) << 16) | (uint32_t(s.channel | s.qualifiers) << 24));
        put32(b, 0);  // sample position
        put32(b, s.lower);
        put32(b, s.upper);
    }
}

void putTexel(std::vector<uint8_t>& b, KtxPixelFormat f, const float* rgb) {
    if (f == KtxPixelFormat::B10g11r11) return put32(b, packB10G11R11(rgb[0], rgb[1], rgb[2]));
    for (int c = 0; c < 4; ++c) {
        const float v = c < 3 ? rgb[c] : 1.0f;
        if (f == KtxPixelFormat::Rgba16f) {
            const uint16_t h = glm::packHalf1x16(v);
            b.push_back(uint8_t(h)), b.push_back(uint8_t(h >> 8));
        } else {
            uint32_t u;
            std::memcpy(&u, &v, 4);
            put32(b, u);
        }
    }
}

void getTexel(const std::vector<uint8_t>& b, size_t at, KtxPixelFormat f, float* rgb) {
    if (f == KtxPixelFormat::B10g11r11) {
        const uint32_t w = get32(b, at);
        rgb[0] = unpackUfloat(w & 0x7FF, 6), rgb[1] = unpackUfloat((w >> 11) & 0x7FF, 6);
        rgb[2] = unpackUfloat(w >> 22, 5);
        return;
    }
    for (size_t c = 0; c < 3; ++c) {
        if (f == KtxPixelFormat::Rgba16f) {
            const size_t o = at + 2 * c;
            rgb[c] = glm::unpackHalf1x16(uint16_t(b[o] | (b[o + 1] << 8)));
        } else {
            const uint32_t u = get32(b, at + 4 * c);
            std::memcpy(&rgb[c], &u, 4);
        }
    }
}

}  // namespace

std::string_view ktxPixelFormatName(KtxPixelFormat f) {
    return f == KtxPixelFormat::Rgba16f ? "rgba16f" : f == KtxPixelFormat::Rgba32f ? "rgba32f" : "b10g11r11";
}

std::optional<KtxPixelFormat> parseKtxPixelFormat(std::string_view name) {
    for (KtxPixelFormat f : {KtxPixelFormat::Rgba16f, KtxPixelFormat::Rgba32f, KtxPixelFormat::B10g11r11})
        if (name == ktxPixelFormatName(f)) return f;
    return std::nullopt;
}

uint32_t packUfloat(float v, int m) {
    const uint32_t max_finite = (30u << m) | ((1u << m) - 1);
    if (!(v > 0.0f)) return 0;  // negative, zero and NaN
    if (std::isinf(v)) return max_finite;
    int e = 0;
    const double fr = std::frexp(double(v), &e);  // v = fr 2^e, fr in [0.5, 1)
    // Exponent of the leading bit e - 1; below 2^-14 the format is denormal with step 2^(-14-m).
    const int lead = std::max(e - 1, -14);
    // Mantissa steps of 2^(lead - m); nearbyint rounds to nearest, ties to even (the default
    // rounding mode), exactly, since v * 2^(m - lead) fits a double.
    const double q = std::nearbyint(std::ldexp(fr, e + m - lead));
    // q in [2^m, 2^(m+1)] for normals ([0, 2^m] for denormals); biased exponent = lead + 15 and
    // the implicit bit adds one to it, so code = (lead + 14) << m + q covers both, and a carry
    // into 2^(m+1) moves on to the next exponent by itself.
    const uint64_t code = (uint64_t(lead + 14) << m) + uint64_t(q);
    return code > max_finite ? max_finite : uint32_t(code);
}

uint32_t packB10G11R11(float r, float g, float b) {
    return packUfloat(r, 6) | (packUfloat(g, 6) << 11) | (packUfloat(b, 5) << 22);
}

Result<std::vector<uint8_t>> encodeKtx2Cube(const std::vector<KtxCubeLevel>& levels, KtxPixelFormat format,
                                            const std::vector<std::pair<std::string, std::string>>& key_values) {
    if (levels.empty()) return makeError(ErrorCode::InvalidArgument, "a KTX2 cube needs at least one level");
    for (size_t k = 0; k < levels.size(); ++k) {
        const int expect = std::max(1, levels[0].size >> k);
        if (levels[k].size != expect || levels[k].rgb.size() != size_t(6) * expect * expect * 3)
            return makeError(ErrorCode::InvalidArgument, "KTX2 level " + std::to_string(k) + " has the wrong size");
    }
    std::vector<uint8_t> b(kIdentifier, kIdentifier + 12);
    put32(b, vkFormat(format));
    put32(b, typeSize(format));
    put32(b, uint32_t(levels[0].size));
    put32(b, uint32_t(levels[0].size));
    put32(b, 0);  // pixelDepth
    put32(b, 0);  // layerCount
    put32(b, 6);  // faceCount
    put32(b, uint32_t(levels.size()));
    put32(b, 0);  // supercompressionScheme
    const size_t index_at = b.size();
    b.resize(b.size() + 4 * 4 + 2 * 8 + levels.size() * 24, 0);
    // Data format descriptor.
    const size_t dfd_at = b.size();
    putDfd(b, format);
    const size_t dfd_len = b.size() - dfd_at;
    // Key/value data, sorted by key, each entry padded to 4 bytes.
    std::vector<std::pair<std::string, std::string>> kv = key_values;
    kv.emplace_back("KTXorientation", "rd");
    kv.emplace_back("KTXwriter", "probe specular");
    std::sort(kv.begin(), kv.end());
    const size_t kvd_at = b.size();
    for (const auto& [k, v] : kv) {
        put32(b, uint32_t(k.size() + 1 + v.size() + 1));
        b.insert(b.end(), k.begin(), k.end());
        b.push_back(0);
        b.insert(b.end(), v.begin(), v.end());
        b.push_back(0);
        pad(b, 4);
    }
    const size_t kvd_len = b.size() - kvd_at;
    set32(b, index_at, uint32_t(dfd_at));
    set32(b, index_at + 4, uint32_t(dfd_len));
    set32(b, index_at + 8, uint32_t(kvd_at));
    set32(b, index_at + 12, uint32_t(kvd_len));
    // Mip data, smallest level first, each aligned to lcm(texel size, 4).
    const size_t align = texelBytes(format);
    for (size_t k = levels.size(); k-- > 0;) {
        pad(b, align);
        const size_t at = b.size();
        for (size_t t = 0; t < levels[k].rgb.size() / 3; ++t) putTexel(b, format, &levels[k].rgb[3 * t]);
        const size_t entry = index_at + 4 * 4 + 2 * 8 + k * 24;
        set64(b, entry, at);
        set64(b, entry + 8, b.size() - at);
        set64(b, entry + 16, b.size() - at);
    }
    return b;
}

Result<KtxCube> decodeKtx2Cube(const std::vector<uint8_t>& b) {
    auto bad = [](const std::string& m) { return makeError(ErrorCode::InputInvalid, m); };
    if (b.size() < 80 || std::memcmp(b.data(), kIdentifier, 12) != 0) return bad("not a KTX 2.0 file");
    const uint32_t vk = get32(b, 12), width = get32(b, 20), faces = get32(b, 36), count = get32(b, 40);
    KtxCube out;
    bool known = false;
    for (KtxPixelFormat f : {KtxPixelFormat::Rgba16f, KtxPixelFormat::Rgba32f, KtxPixelFormat::B10g11r11})
        if (vk == vkFormat(f)) out.format = f, known = true;
    if (!known) return bad("vkFormat " + std::to_string(vk) + " is not read (rgba16f, rgba32f, b10g11r11)");
    if (faces != 6) return bad("not a cube map (faceCount " + std::to_string(faces) + ")");
    if (get32(b, 44) != 0) return bad("supercompressed KTX2 files are not read");
    if (count == 0 || count > 32 || width == 0 || width > 65536) return bad("bad level count or size");
    if (80 + size_t(count) * 24 > b.size()) return bad("level index outside the file");
    const size_t texel = texelBytes(out.format);
    const size_t kvd_at = get32(b, 56), kvd_len = get32(b, 60);
    if (kvd_at + kvd_len > b.size()) return bad("key/value data outside the file");
    for (size_t p = kvd_at; p + 4 <= kvd_at + kvd_len;) {
        const uint32_t n = get32(b, p);
        if (p + 4 + n > kvd_at + kvd_len) return bad("bad key/value entry");
        const std::string s(reinterpret_cast<const char*>(&b[p + 4]), n);
        const size_t z = s.find('\0');
        out.key_values.emplace_back(s.substr(0, z), z == std::string::npos ? "" : s.substr(z + 1, s.size() - z - 2));
        p += 4 + n;
        p = (p + 3) / 4 * 4;
    }
    for (uint32_t k = 0; k < count; ++k) {
        const size_t entry = 80 + size_t(k) * 24;
        const uint64_t at = get64(b, entry), len = get64(b, entry + 8);
        KtxCubeLevel lv;
        lv.size = std::max(1, int(width >> k));
        const size_t texels = size_t(6) * lv.size * lv.size;
        if (len != texels * texel || at > b.size() || len > b.size() - at)
            return bad("level " + std::to_string(k) + " is outside the file");
        lv.rgb.resize(texels * 3);
        for (size_t t = 0; t < texels; ++t) getTexel(b, size_t(at) + t * texel, out.format, &lv.rgb[3 * t]);
        out.levels.push_back(std::move(lv));
    }
    return out;
}

Result<KtxCube> readKtx2CubeFile(const std::string& path, uint64_t max_bytes) {
    if (Status st = checkRegularFile(path); !st) return st.error();
    std::error_code ec;
    const uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) return makeError(ErrorCode::InputUnreadable, "cannot read: " + ec.message(), path);
    if (size > max_bytes)
        return makeError(ErrorCode::InputInvalid,
                         "KTX2 file of " + std::to_string(size >> 20) + " MiB, more than the limit of " +
                             std::to_string(max_bytes >> 20) + " MiB",
                         path);
    std::ifstream f(path, std::ios::binary);
    std::vector<uint8_t> bytes(static_cast<size_t>(size));
    if (!f || !f.read(reinterpret_cast<char*>(bytes.data()), std::streamsize(size)))
        return makeError(ErrorCode::InputUnreadable, "cannot read", path);
    Result<KtxCube> cube = decodeKtx2Cube(bytes);
    if (!cube) return makeError(cube.error().code, "KTX2: " + cube.error().message, path);
    return cube;
}

}  // namespace probe
