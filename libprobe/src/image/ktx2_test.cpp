// SPDX-License-Identifier: Apache-2.0
// KTX2 cube writer: header, index, data format descriptor and key/value bytes as the KTX 2.0 and
// Khronos Data Format specifications lay them out (read here byte by byte), and the round trip.
#include <probe/ktx2.h>

#include <cstring>

#include <gtest/gtest.h>

namespace probe {
namespace {

uint32_t u32(const std::vector<uint8_t>& b, size_t at) {
    return uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 | uint32_t(b[at + 3]) << 24;
}
uint64_t u64(const std::vector<uint8_t>& b, size_t at) { return u32(b, at) | uint64_t(u32(b, at + 4)) << 32; }

std::vector<KtxCubeLevel> chain(int size, int levels) {
    std::vector<KtxCubeLevel> out;
    for (int k = 0; k < levels; ++k) {
        KtxCubeLevel lv;
        lv.size = size >> k;
        lv.rgb.resize(size_t(6) * lv.size * lv.size * 3);
        for (size_t t = 0; t < lv.rgb.size(); ++t) lv.rgb[t] = float(k) + 0.001f * float(t % 997);
        out.push_back(lv);
    }
    return out;
}

TEST(Ktx2, HeaderIndexAndDescriptorBytes) {
    auto b = encodeKtx2Cube(chain(8, 3), KtxPixelFormat::Rgba16f, {{"probe:roughness", "0 0.5 1"}});
    ASSERT_TRUE(b.ok());
    const std::vector<uint8_t>& f = *b;
    const uint8_t id[12] = {0xAB, 'K', 'T', 'X', ' ', '2', '0', 0xBB, '\r', '\n', 0x1A, '\n'};
    EXPECT_EQ(std::memcmp(f.data(), id, 12), 0);
    EXPECT_EQ(u32(f, 12), 97u);  // VK_FORMAT_R16G16B16A16_SFLOAT
    EXPECT_EQ(u32(f, 16), 2u);   // typeSize
    EXPECT_EQ(u32(f, 20), 8u);
    EXPECT_EQ(u32(f, 24), 8u);
    EXPECT_EQ(u32(f, 28), 0u);  // pixelDepth
    EXPECT_EQ(u32(f, 32), 0u);  // layerCount
    EXPECT_EQ(u32(f, 36), 6u);  // faceCount
    EXPECT_EQ(u32(f, 40), 3u);  // levelCount
    EXPECT_EQ(u32(f, 44), 0u);  // no supercompression
    // DFD right after the level index: total 4 + 24 + 4 * 16 bytes.
    const uint32_t dfd = u32(f, 48);
    EXPECT_EQ(dfd, 80u + 3 * 24);
    EXPECT_EQ(u32(f, 52), 92u);
    EXPECT_EQ(u32(f, dfd), 92u);
    EXPECT_EQ(u32(f, dfd + 4), 0u);                // Khronos, basic block
    EXPECT_EQ(u32(f, dfd + 8), 2u | (88u << 16));  // version 2, block size 88
    EXPECT_EQ(f[dfd + 12], 1);                     // RGBSDA
    EXPECT_EQ(f[dfd + 13], 1);                     // BT.709 primaries
    EXPECT_EQ(f[dfd + 14], 1);                     // linear
    EXPECT_EQ(f[dfd + 20], 8);                     // bytesPlane0
    const uint8_t ids[4] = {0, 1, 2, 15};
    for (int c = 0; c < 4; ++c) {
        const size_t s = dfd + 28 + 16 * size_t(c);
        EXPECT_EQ(u32(f, s), uint32_t(16 * c) | (15u << 16) | (uint32_t(ids[c] | 0xC0) << 24)) << c;
        EXPECT_EQ(u32(f, s + 8), 0xBF800000u);
        EXPECT_EQ(u32(f, s + 12), 0x3F800000u);
    }
    // Key/values sorted by key: KTXorientation, KTXwriter, probe:roughness.
    const uint32_t kvd = u32(f, 56);
    EXPECT_EQ(kvd, dfd + 92);
    const uint32_t n0 = u32(f, kvd);
    EXPECT_EQ(std::string(reinterpret_cast<const char*>(&f[kvd + 4]), n0), std::string("KTXorientation\0rd\0", 18));
    // Levels: level 0 in the index first, the smallest level first in the file, aligned to 8.
    uint64_t prev_end = 0;
    for (int k = 2; k >= 0; --k) {
        const uint64_t at = u64(f, 80 + 24 * size_t(k)), len = u64(f, 88 + 24 * size_t(k));
        EXPECT_EQ(at % 8, 0u);
        EXPECT_EQ(len, uint64_t(6) * (8 >> k) * (8 >> k) * 8);
        EXPECT_EQ(u64(f, 96 + 24 * size_t(k)), len);
        EXPECT_GE(at, prev_end);
        prev_end = at + len;
    }
    EXPECT_EQ(prev_end, f.size());
}

TEST(Ktx2, RoundTrip) {
    const auto in = chain(16, 5);
    for (KtxPixelFormat fmt : {KtxPixelFormat::Rgba16f, KtxPixelFormat::Rgba32f}) {
        auto b = encodeKtx2Cube(in, fmt, {{"probe:roughness", "0 0.25 0.5 0.75 1"}});
        ASSERT_TRUE(b.ok());
        auto c = decodeKtx2Cube(*b);
        ASSERT_TRUE(c.ok()) << c.error().message;
        EXPECT_EQ(c->format, fmt);
        ASSERT_EQ(c->levels.size(), 5u);
        // half: 11 significant bits, relative rounding 2^-11; float: exact.
        const double tol = fmt == KtxPixelFormat::Rgba16f ? 1.0 / 2048 : 0.0;
        for (size_t k = 0; k < 5; ++k)
            for (size_t t = 0; t < in[k].rgb.size(); ++t)
                ASSERT_LE(std::abs(c->levels[k].rgb[t] - in[k].rgb[t]), tol * std::abs(in[k].rgb[t])) << k << " " << t;
        bool found = false;
        for (const auto& [key, v] : c->key_values) found |= key == "probe:roughness" && v == "0 0.25 0.5 0.75 1";
        EXPECT_TRUE(found);
    }
}

TEST(Ktx2, Errors) {
    auto levels = chain(8, 2);
    levels[1].size = 3;
    EXPECT_FALSE(encodeKtx2Cube(levels, KtxPixelFormat::Rgba16f, {}).ok());
    auto b = encodeKtx2Cube(chain(8, 2), KtxPixelFormat::Rgba32f, {});
    ASSERT_TRUE(b.ok());
    std::vector<uint8_t> cut(b->begin(), b->end() - 16);
    auto r = decodeKtx2Cube(cut);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::InputInvalid);
    std::vector<uint8_t> junk(100, 7);
    EXPECT_FALSE(decodeKtx2Cube(junk).ok());
}

// Hostile headers: a level index longer than the file, and offsets near 2^64 that would wrap a
// bounds check written as at + len > size. Refused, never read out of bounds (ASan job).
TEST(Ktx2, HostileIndexIsRefused) {
    auto b = encodeKtx2Cube(chain(8, 1), KtxPixelFormat::Rgba16f, {});
    ASSERT_TRUE(b.ok());
    std::vector<uint8_t> head(b->begin(), b->begin() + 104);  // header + one index entry
    head[40] = 32;                                            // levelCount 32: 32 entries past the end
    auto r = decodeKtx2Cube(head);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("level index outside the file"), std::string::npos) << r.error().message;
    std::vector<uint8_t> wrap(*b);
    for (int i = 0; i < 8; ++i) wrap[80 + size_t(i)] = 0xFF;  // byteOffset = 2^64 - 1
    r = decodeKtx2Cube(wrap);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.error().message.find("outside the file"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace probe
