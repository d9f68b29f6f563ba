// SPDX-License-Identifier: Apache-2.0
// Tests of the Radiance .hdr / PFM reader. Every input file is built byte by byte here following
// the format descriptions (Ward, "Real Pixels", Graphics Gems II; the Radiance picture file
// format notes; the PFM description of Debevec/HDRShop), so the expected values are known
// exactly; plus the real maps of /work/shared/data against INVENTORY.txt (iinfo --stats).
#include "image/hdr_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <probe/env_input.h>
#include <probe/image_io.h>

namespace fs = std::filesystem;

namespace probe {
namespace {

using Bytes = std::string;

std::string scratch(const std::string& name) {
    fs::path dir = fs::path(PROBE_BUILD_DIR) / "test_scratch" / "hdr_reader" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

void writeFile(const std::string& path, const Bytes& b) {
    std::ofstream f(path, std::ios::binary);
    f.write(b.data(), std::streamsize(b.size()));
}

Bytes px(int r, int g, int b, int e) { return Bytes{char(r), char(g), char(b), char(e)}; }

// e = 136 makes the value equal to the mantissa: m * 2^(136 - 136).
constexpr int kUnitExp = 136;

Bytes hdrHeader(const std::string& res, const std::string& extra = "", const std::string& format = "32-bit_rle_rgbe") {
    return "#?RADIANCE\n# made by hdr_reader_test\n" + extra + "FORMAT=" + format + "\n\n" + res + "\n";
}

// A 3x2 image with pixels a b c / d e f; pixel k has mantissas (10k+10, 10k+11, 10k+12).
Bytes labelled(int k) { return px(10 * k + 10, 10 * k + 11, 10 * k + 12, kUnitExp); }
float labelValue(int k, int c) { return float(10 * k + 10 + c); }

TEST(HdrReader, AllEightOrientationsDeliverTheStandardImage) {
    const std::string dir = scratch("orient");
    // Image (column i left->right, row j top->bottom): a b c / d e f  (a=0 ... f=5).
    // File pixel order per resolution string, written out by hand from the Radiance notes:
    // the first axis is the scanline order, '-Y' = from the top, '+X' = from the left.
    struct Case {
        const char* res;
        int order[6];
    } cases[] = {
        {"-Y 2 +X 3", {0, 1, 2, 3, 4, 5}},  // standard
        {"-Y 2 -X 3", {2, 1, 0, 5, 4, 3}}, {"+Y 2 +X 3", {3, 4, 5, 0, 1, 2}}, {"+Y 2 -X 3", {5, 4, 3, 2, 1, 0}},
        {"+X 3 -Y 2", {0, 3, 1, 4, 2, 5}},  // columns from the left, each from the top
        {"+X 3 +Y 2", {3, 0, 4, 1, 5, 2}}, {"-X 3 -Y 2", {2, 5, 1, 4, 0, 3}}, {"-X 3 +Y 2", {5, 2, 4, 1, 3, 0}},
    };
    for (const Case& c : cases) {
        Bytes file = hdrHeader(c.res);
        for (int k : c.order) file += labelled(k);
        const std::string path = dir + "/o.hdr";
        writeFile(path, file);
        auto img = readImage(path);
        ASSERT_TRUE(img) << c.res << ": " << img.error().message;
        EXPECT_EQ(img->width, 3) << c.res;
        EXPECT_EQ(img->height, 2) << c.res;
        EXPECT_EQ(img->info.format, "hdr");
        for (int k = 0; k < 6; ++k)
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_EQ(img->rgb[size_t(k) * 3 + ch], labelValue(k, ch)) << c.res << " pixel " << k;
        // Streaming, one row at a time, gives the same.
        auto r = openImage(path);
        ASSERT_TRUE(r);
        float row[9];
        for (int j = 0; j < 2; ++j) {
            ASSERT_TRUE((*r)->readRows(j, 1, row)) << c.res;
            for (int i = 0; i < 3; ++i) EXPECT_EQ(row[i * 3], labelValue(j * 3 + i, 0)) << c.res;
        }
    }
}

TEST(HdrReader, NewStyleRleHandWritten) {
    // One 8-pixel scanline: marker 2,2,0,8 then four planes (count > 128 = run of count-128).
    Bytes file = hdrHeader("-Y 1 +X 8");
    file += Bytes{2, 2, 0, 8};
    file += Bytes{char(136), 5};                // R: run of 8 fives
    file += Bytes{8, 1, 2, 3, 4, 5, 6, 7, 8};   // G: literal of 8
    file += Bytes{char(130), 7, char(134), 9};  // B: 2 sevens, 6 nines
    file += Bytes{char(136), char(kUnitExp)};   // E
    const std::string dir = scratch("rle");
    writeFile(dir + "/r.hdr", file);
    auto img = readImage(dir + "/r.hdr");
    ASSERT_TRUE(img) << img.error().message;
    const float want_b[8] = {7, 7, 9, 9, 9, 9, 9, 9};
    for (int i = 0; i < 8; ++i) {
        EXPECT_EQ(img->rgb[i * 3 + 0], 5.0f);
        EXPECT_EQ(img->rgb[i * 3 + 1], float(i + 1));
        EXPECT_EQ(img->rgb[i * 3 + 2], want_b[i]);
    }
}

// The encoder Ward's paper describes (runs of >= 3 as count|128, the rest as literals of at
// most 128), written independently of the reader.
Bytes rleScanline(const std::vector<std::array<uint8_t, 4>>& line) {
    const int n = int(line.size());
    Bytes out{2, 2, char(n >> 8), char(n & 255)};
    for (int ch = 0; ch < 4; ++ch) {
        int i = 0;
        while (i < n) {
            int run = 1;
            while (i + run < n && run < 127 && line[i + run][ch] == line[i][ch]) ++run;
            if (run >= 3) {
                out += char(128 + run);
                out += char(line[i][ch]);
                i += run;
                continue;
            }
            int lit = 0;
            while (i + lit < n && lit < 128) {
                int r2 = 1;
                while (i + lit + r2 < n && r2 < 3 && line[i + lit + r2][ch] == line[i + lit][ch]) ++r2;
                if (r2 >= 3) break;
                ++lit;
            }
            out += char(lit);
            for (int k = 0; k < lit; ++k) out += char(line[i + k][ch]);
            i += lit;
        }
    }
    return out;
}

TEST(HdrReader, RleAndFlatScanlinesAgreeOnAWideImage) {
    const int w = 300, h = 5;  // > 127 and > 128: long runs and long literals are split
    std::vector<std::vector<std::array<uint8_t, 4>>> rows(h, std::vector<std::array<uint8_t, 4>>(w));
    std::mt19937 rng(7);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const bool flat_region = (i / 40) % 2 == 0;  // alternating runs and noise
            rows[j][i] = {uint8_t(flat_region ? 50 + j : rng() % 256), uint8_t(flat_region ? 60 : rng() % 256),
                          uint8_t(i % 256), uint8_t(120 + (i % 16))};
        }
    Bytes rle = hdrHeader("-Y 5 +X 300"), flat = rle;
    for (int j = 0; j < h; ++j) {
        rle += rleScanline(rows[j]);
        for (const auto& p : rows[j]) flat += Bytes(reinterpret_cast<const char*>(p.data()), 4);
    }
    const std::string dir = scratch("rle_flat");
    writeFile(dir + "/rle.hdr", rle);
    writeFile(dir + "/flat.hdr", flat);
    auto a = readImage(dir + "/rle.hdr");
    auto b = readImage(dir + "/flat.hdr");
    ASSERT_TRUE(a) << a.error().message;
    ASSERT_TRUE(b) << b.error().message;
    ASSERT_EQ(a->rgb.size(), size_t(w) * h * 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            for (int c = 0; c < 3; ++c) {
                const auto& p = rows[j][i];
                // Ward's rgbe2float: m * 2^(e - 136); e >= 120 here, never 0.
                const float want = float(p[c]) * std::ldexp(1.0f, int(p[3]) - 136);
                ASSERT_EQ(a->rgb[(size_t(j) * w + i) * 3 + c], want) << i << "," << j;
                ASSERT_EQ(b->rgb[(size_t(j) * w + i) * 3 + c], want) << i << "," << j;
            }
}

// The streamed projection of a .hdr big enough for the decoder thread (> 2^20 pixels) equals
// the inline one (--threads 1) bit for bit, and a file cut short mid-stream fails the same way
// on both paths, naming the file, with nothing returned.
TEST(HdrReader, StreamedProjectionThreadedAndInlineAgree) {
    const int w = 1536, h = 768;  // 1.18 Mpixel: above env_input's inline threshold
    Bytes file = hdrHeader("-Y 768 +X 1536");
    file.reserve(file.size() + size_t(w) * h * 4);
    std::mt19937 rng(11);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)  // flat scanlines: the first byte (>= 100) is never an RLE marker
            file += px(100 + int(rng() % 150), 100 + (i * 7 + j) % 150, 100 + (j % 150), 120 + int(rng() % 24));
    const std::string dir = scratch("streamed");
    writeFile(dir + "/full.hdr", file);
    writeFile(dir + "/cut.hdr", file.substr(0, file.size() * 3 / 5));
    auto project = [&](const std::string& path, int threads) {
        EnvInputOptions opt;
        opt.paths = {path};
        opt.project.exec.threads = threads;
        return projectEnvironmentFile(opt);
    };
    auto inline_run = project(dir + "/full.hdr", 1);
    auto threaded = project(dir + "/full.hdr", 2);
    ASSERT_TRUE(inline_run) << inline_run.error().message;
    ASSERT_TRUE(threaded) << threaded.error().message;
    ASSERT_EQ(inline_run->radiance.rgb.size(), threaded->radiance.rgb.size());
    EXPECT_EQ(std::memcmp(inline_run->radiance.rgb.data(), threaded->radiance.rgb.data(),
                          inline_run->radiance.rgb.size() * sizeof(inline_run->radiance.rgb[0])),
              0);
    EXPECT_EQ(inline_run->stats.max, threaded->stats.max);
    for (int threads : {1, 2}) {
        auto cut = project(dir + "/cut.hdr", threads);
        ASSERT_FALSE(cut) << threads;
        EXPECT_EQ(cut.error().code, ErrorCode::InputUnreadable) << threads;
        EXPECT_EQ(cut.error().path, dir + "/cut.hdr") << threads;
        EXPECT_NE(cut.error().message.find("truncated"), std::string::npos) << cut.error().message;
    }
}

// Six faces through the decoder thread's ring: odd face rows (the ring's reads and batches
// reach face boundaries at varying offsets) and every chunking give the bits of the
// inline run.
TEST(HdrReader, StreamedFacesThreadedAndInlineAgree) {
    const int n = 419;  // 6 * 419^2 = 1.05 Mpixel: above the inline threshold
    const std::string dir = scratch("streamed_faces");
    std::vector<std::string> paths;
    std::mt19937 rng(5);
    for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"}) {
        Bytes file = hdrHeader("-Y 419 +X 419");
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                file += px(100 + int(rng() % 150), 100 + (i + j) % 150, 110, 120 + int(rng() % 16));
        paths.push_back(dir + "/" + f + ".hdr");
        writeFile(paths.back(), file);
    }
    auto project = [&](int threads, int chunk) {
        EnvInputOptions opt;
        opt.paths = paths;
        opt.project.exec.threads = threads;
        opt.chunk_rows = chunk;
        return projectEnvironmentFile(opt);
    };
    auto ref = project(1, 0);
    ASSERT_TRUE(ref) << ref.error().message;
    for (auto [threads, chunk] :
         {std::pair{2, 0}, std::pair{2, 1}, std::pair{2, 3}, std::pair{2, 64}, std::pair{1, 7}}) {
        auto got = project(threads, chunk);
        ASSERT_TRUE(got) << got.error().message;
        ASSERT_EQ(ref->radiance.rgb.size(), got->radiance.rgb.size());
        EXPECT_EQ(std::memcmp(ref->radiance.rgb.data(), got->radiance.rgb.data(),
                              ref->radiance.rgb.size() * sizeof(ref->radiance.rgb[0])),
                  0)
            << "threads " << threads << " chunk " << chunk;
        EXPECT_EQ(ref->stats.max, got->stats.max);
    }
}

TEST(HdrReader, OldStyleRepeatMarkersAndZeroExponent) {
    // Old-style RLE: (1,1,1,n) repeats the previous pixel n times; consecutive markers shift
    // the count by 8 bits. Width 5: P (1,1,1,3) Q -> P P P P Q. Row 2: Z (1,1,1,4) with Z = 0.
    Bytes file = hdrHeader("-Y 2 +X 5") + px(3, 4, 5, kUnitExp) + px(1, 1, 1, 3) + px(9, 8, 7, kUnitExp + 1) +
                 px(200, 100, 50, 0) + px(1, 1, 1, 4);
    const std::string dir = scratch("oldrle");
    writeFile(dir + "/o.hdr", file);
    auto img = readImage(dir + "/o.hdr");
    ASSERT_TRUE(img) << img.error().message;
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(img->rgb[i * 3 + 0], 3.0f);
        EXPECT_EQ(img->rgb[i * 3 + 2], 5.0f);
    }
    EXPECT_EQ(img->rgb[4 * 3 + 0], 18.0f);  // 9 * 2^1
    for (int i = 5; i < 10; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(img->rgb[i * 3 + c], 0.0f);  // e == 0 is black
}

TEST(HdrReader, ExposureLinesMultiplyAndAreDividedOut) {
    Bytes file = hdrHeader("-Y 1 +X 2", "EXPOSURE=2\nSOFTWARE=some tool 1.0\nEXPOSURE= 4.0e0 \nGAMMA=1\nVIEW= -vtv\n") +
                 px(64, 32, 16, kUnitExp) + px(8, 0, 128, kUnitExp + 2);
    const std::string dir = scratch("exposure");
    writeFile(dir + "/e.hdr", file);
    auto img = readImage(dir + "/e.hdr");
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->info.exposure, 8.0);
    const float want[6] = {8, 4, 2, 4, 0, 64};  // / 8; the second pixel is (8, 0, 128) * 4 / 8
    for (int k = 0; k < 6; ++k) EXPECT_EQ(img->rgb[k], want[k]) << k;
}

TEST(HdrReader, XyzeConvertedToRec709) {
    // X = 1 (mantissa 128, e = 129: 128 * 2^-7), then Y = 1, then Z = 1. Each gives one column
    // of the standard XYZ -> linear sRGB (D65) matrix (IEC 61966-2-1, Lindbloom's 7 digits).
    Bytes file =
        hdrHeader("-Y 1 +X 3", "", "32-bit_rle_xyze") + px(128, 0, 0, 129) + px(0, 128, 0, 129) + px(0, 0, 128, 129);
    const std::string dir = scratch("xyze");
    writeFile(dir + "/x.hdr", file);
    auto img = readImage(dir + "/x.hdr");
    ASSERT_TRUE(img) << img.error().message;
    const double m[3][3] = {
        {3.2404542, -1.5371385, -0.4985314}, {-0.9692660, 1.8760108, 0.0415560}, {0.0556434, -0.2040259, 1.0572252}};
    constexpr double kFloatRounding = 1e-6;  // the result is stored as float
    for (int col = 0; col < 3; ++col)
        for (int row = 0; row < 3; ++row) EXPECT_NEAR(img->rgb[col * 3 + row], m[row][col], kFloatRounding);
    EXPECT_EQ(img->info.colorspace, "lin_rec709");
}

TEST(HdrReader, PrimariesRecordedOnlyWhenMeaningful) {
    const std::string dir = scratch("primaries");
    auto chroma = [&](const std::string& line) {
        writeFile(dir + "/p.hdr", hdrHeader("-Y 1 +X 1", line) + px(1, 2, 3, kUnitExp));
        auto r = openImage(dir + "/p.hdr");
        EXPECT_TRUE(r) << line;
        return r ? (*r)->info().chromaticities : std::nullopt;
    };
    EXPECT_FALSE(chroma("PRIMARIES=0 0 0 0 0 0 0 0\n"));                                  // Photoshop's placeholder
    EXPECT_FALSE(chroma("PRIMARIES=0.640 0.330 0.290 0.600 0.150 0.060 0.333 0.333\n"));  // Radiance default
    auto p3 = chroma("PRIMARIES=0.680 0.320 0.265 0.690 0.150 0.060 0.3127 0.3290\n");    // Display P3
    ASSERT_TRUE(p3);
    EXPECT_FLOAT_EQ((*p3)[0], 0.680f);
    EXPECT_FLOAT_EQ((*p3)[3], 0.690f);
}

TEST(HdrReader, MalformedFilesAreErrors) {
    const std::string dir = scratch("bad");
    struct Case {
        const char* what;
        Bytes bytes;
        ErrorCode code;
    };
    Bytes good_rle =
        hdrHeader("-Y 1 +X 8") + Bytes{2, 2, 0, 8, char(136), 5, char(136), 5, char(136), 5, char(136), char(kUnitExp)};
    const Case cases[] = {
        {"no header end", "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n", ErrorCode::InputUnreadable},
        {"no resolution", "#?RADIANCE\n\n", ErrorCode::InputUnreadable},
        {"bad resolution", hdrHeader("-Y 2 +Y 3") + px(1, 1, 1, 1), ErrorCode::InputUnreadable},
        {"negative size", hdrHeader("-Y -2 +X 3") + px(1, 1, 1, 1), ErrorCode::InputUnreadable},
        {"zero width", hdrHeader("-Y 2 +X 0") + px(1, 1, 1, 1), ErrorCode::InputInvalid},
        {"absurd size", hdrHeader("-Y 2000000000 +X 2000000000"), ErrorCode::InputInvalid},
        {"huge number", hdrHeader("-Y 99999999999999999999 +X 3"), ErrorCode::InputUnreadable},
        {"unknown format", hdrHeader("-Y 1 +X 1", "", "16-bit_something") + px(1, 2, 3, 4), ErrorCode::Unsupported},
        {"bad exposure", hdrHeader("-Y 1 +X 1", "EXPOSURE=-1\n") + px(1, 2, 3, 4), ErrorCode::InputInvalid},
        {"truncated flat",
         hdrHeader("-Y 2 +X 3") + px(1, 2, 3, 130) + px(1, 2, 3, 130) + px(1, 2, 3, 130) + px(1, 2, 3, 130),
         ErrorCode::InputUnreadable},
        {"truncated rle", good_rle.substr(0, good_rle.size() - 1), ErrorCode::InputUnreadable},
        {"run past end",
         hdrHeader("-Y 1 +X 8") + Bytes{2, 2, 0, 8, char(137), 5, char(136), 5, char(136), 5, char(136), 1},
         ErrorCode::InputUnreadable},
        {"literal past end", hdrHeader("-Y 1 +X 8") + Bytes{2, 2, 0, 8, 9,         1, 2,         3, 4,         5,
                                                            6, 7, 8, 9, char(136), 5, char(136), 5, char(136), 1},
         ErrorCode::InputUnreadable},
        {"zero literal", hdrHeader("-Y 1 +X 8") + Bytes{2, 2, 0, 8, 0, 0, 0, 0}, ErrorCode::InputUnreadable},
        {"length mismatch",
         hdrHeader("-Y 1 +X 8") + Bytes{2, 2, 0, 9, char(136), 5, char(136), 5, char(136), 5, char(136), 1},
         ErrorCode::InputUnreadable},
        {"old repeat first", hdrHeader("-Y 1 +X 4") + px(1, 1, 1, 3) + px(1, 2, 3, 4), ErrorCode::InputUnreadable},
        {"old repeat past end", hdrHeader("-Y 1 +X 4") + px(5, 5, 5, 5) + px(1, 1, 1, 4), ErrorCode::InputUnreadable},
    };
    for (const Case& c : cases) {
        writeFile(dir + "/bad.hdr", c.bytes);
        auto img = readImage(dir + "/bad.hdr");
        ASSERT_FALSE(img) << c.what;
        EXPECT_EQ(img.error().code, c.code) << c.what << ": " << img.error().message;
        EXPECT_EQ(img.error().path, dir + "/bad.hdr");
        EXPECT_EQ(img.error().message.find('\n'), std::string::npos) << c.what;
    }
    // The good variant of the RLE cases decodes: the cases above fail for the stated reason.
    writeFile(dir + "/good.hdr", good_rle);
    EXPECT_TRUE(readImage(dir + "/good.hdr"));
    ReadOptions small;
    small.max_pixels = 5;
    writeFile(dir + "/six.hdr", hdrHeader("-Y 2 +X 3") + Bytes(24, char(100)));
    auto six = openImage(dir + "/six.hdr", small);
    ASSERT_FALSE(six);
    EXPECT_EQ(six.error().message, "image is 3x2 = 6 pixels, more than the limit of 5");
    EXPECT_EQ(six.error().hint, ErrorHint::MaxPixels);
}

TEST(HdrReader, RandomMutationsNeverCrash) {
    // A smoke version of the fuzzer (fuzz/): byte flips, truncations and insertions of a valid
    // RLE file. Each read must end in a value or an Error (ASan/UBSan in CI check the rest).
    Bytes base = hdrHeader("-Y 4 +X 40", "EXPOSURE=1.5\n");
    std::vector<std::array<uint8_t, 4>> line(40);
    for (int i = 0; i < 40; ++i) line[i] = {uint8_t(i < 20 ? 7 : i), 9, uint8_t(200 - i), 130};
    for (int j = 0; j < 4; ++j) base += rleScanline(line);
    const std::string dir = scratch("mutate");
    std::mt19937 rng(12345);
    int ok = 0, errors = 0;
    ReadOptions opt;
    opt.max_pixels = 1 << 20;
    for (int iter = 0; iter < 400; ++iter) {
        Bytes b = base;
        const int edits = 1 + int(rng() % 4);
        for (int e = 0; e < edits; ++e) {
            const size_t pos = rng() % b.size();
            switch (rng() % 3) {
                case 0:
                    b[pos] = char(rng() % 256);
                    break;
                case 1:
                    b.resize(pos);
                    break;
                default:
                    b.insert(pos, 1, char(rng() % 256));
                    break;
            }
            if (b.empty()) b = "#";
        }
        writeFile(dir + "/m.hdr", b);
        auto img = readImage(dir + "/m.hdr", opt);
        (img ? ok : errors)++;
    }
    EXPECT_EQ(ok + errors, 400);
    EXPECT_GT(errors, 0);  // truncations alone guarantee some
}

// ---------------------------------------------------------------------------------------------
// PFM

Bytes floatBytes(float f, bool little) {
    uint32_t u;
    std::memcpy(&u, &f, 4);
    Bytes b(4, '\0');
    for (int k = 0; k < 4; ++k) b[size_t(little ? k : 3 - k)] = char((u >> (8 * k)) & 255);
    return b;
}

TEST(PfmReader, BothEndiannessesBottomUpRows) {
    const std::string dir = scratch("pfm");
    // 2x3 RGB image; the value of (i, j, c) is i + 10 j + 0.25 c (exact in float). PFM stores
    // the bottom row (j = 2) first.
    for (bool little : {true, false}) {
        Bytes file = std::string("PF\n2 3\n") + (little ? "-1.0" : "1.0") + "\n";
        for (int j = 2; j >= 0; --j)
            for (int i = 0; i < 2; ++i)
                for (int c = 0; c < 3; ++c) file += floatBytes(float(i) + 10.0f * float(j) + 0.25f * float(c), little);
        writeFile(dir + "/c.pfm", file);
        auto img = readImage(dir + "/c.pfm");
        ASSERT_TRUE(img) << img.error().message;
        EXPECT_EQ(img->info.format, "pfm");
        EXPECT_EQ(img->width, 2);
        EXPECT_EQ(img->height, 3);
        for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 2; ++i)
                for (int c = 0; c < 3; ++c)
                    EXPECT_EQ(img->rgb[(size_t(j) * 2 + i) * 3 + c], float(i) + 10.0f * float(j) + 0.25f * float(c))
                        << little << " " << i << "," << j;
    }
}

TEST(PfmReader, GreyReplicatedAndNonFiniteKept) {
    const std::string dir = scratch("pfm_grey");
    Bytes file = "Pf 3 1 -1\n" + floatBytes(1.5f, true) + floatBytes(INFINITY, true) + floatBytes(-2.0f, true);
    writeFile(dir + "/g.pfm", file);
    auto img = readImage(dir + "/g.pfm");
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->info.file_channels, 1);
    for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(img->rgb[c], 1.5f);
        EXPECT_TRUE(std::isinf(img->rgb[3 + c]));  // the caller's --nonfinite policy decides
        EXPECT_EQ(img->rgb[6 + c], -2.0f);
    }
}

TEST(PfmReader, MalformedFilesAreErrors) {
    const std::string dir = scratch("pfm_bad");
    struct Case {
        const char* what;
        Bytes bytes;
        ErrorCode code;
    } cases[] = {
        {"truncated data", "PF\n2 2\n-1.0\n" + Bytes(40, '\0'), ErrorCode::InputUnreadable},
        {"truncated header", "PF\n2 2\n", ErrorCode::InputUnreadable},
        {"zero scale", "PF\n1 1\n0\n" + Bytes(12, '\0'), ErrorCode::InputInvalid},
        {"nan scale", "PF\n1 1\nnan\n" + Bytes(12, '\0'), ErrorCode::InputInvalid},
        {"zero size", "PF\n0 1\n-1\n" + Bytes(12, '\0'), ErrorCode::InputInvalid},
        {"bad width", "PF\nx 1\n-1\n" + Bytes(12, '\0'), ErrorCode::InputUnreadable},
        {"absurd size", "PF\n100000 100000\n-1\n" + Bytes(12, '\0'), ErrorCode::InputInvalid},
    };
    for (const Case& c : cases) {
        writeFile(dir + "/bad.pfm", c.bytes);
        auto img = readImage(dir + "/bad.pfm");
        ASSERT_FALSE(img) << c.what;
        EXPECT_EQ(img.error().code, c.code) << c.what << ": " << img.error().message;
    }
}

// ---------------------------------------------------------------------------------------------
// Dispatch and real data

TEST(HdrReader, DispatchIsByMagicNotName) {
    const std::string dir = scratch("dispatch");
    writeFile(dir + "/really_hdr.exr", hdrHeader("-Y 1 +X 1") + px(4, 5, 6, kUnitExp));
    auto img = readImage(dir + "/really_hdr.exr");
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_EQ(img->info.format, "hdr");
    EXPECT_EQ(img->rgb[2], 6.0f);
    writeFile(dir + "/rgbe.pic", "#?RGBE\n\n-Y 1 +X 1\n" + px(4, 5, 6, kUnitExp));
    EXPECT_TRUE(readImage(dir + "/rgbe.pic"));
    writeFile(dir + "/text.exr", "PFFT, this is a text file\n");
    auto text = readImage(dir + "/text.exr");
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, ErrorCode::InputUnreadable);
}

struct Stats {
    double mn[3], mx[3], avg[3];
};

Stats statsOf(const Image& img) {
    Stats s{{1e30, 1e30, 1e30}, {-1e30, -1e30, -1e30}, {0, 0, 0}};
    const size_t n = img.rgb.size() / 3;
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = img.rgb[i * 3 + c];
            s.mn[c] = std::min(s.mn[c], v);
            s.mx[c] = std::max(s.mx[c], v);
            s.avg[c] += v;
        }
    for (double& a : s.avg) a /= double(n);
    return s;
}

TEST(HdrReader, SharedDataMapsMatchInventory) {
    const std::string root = std::string(PROBE_SHARED_DATA_DIR) + "/envmaps/";
    if (!fs::exists(root + "INVENTORY.txt")) GTEST_SKIP() << "shared data absent: " << root;
    // INVENTORY.txt (OpenImageIO iinfo --stats), printed with 6 decimals.
    struct Want {
        const char* file;
        int w, h;
        Stats s;
    } wants[] = {
        {"usc-ict-lowres-probulator/ennis.hdr",
         256,
         128,
         {{0, 0, 0}, {103.5, 78.5, 71.5}, {0.873980, 0.827019, 0.872859}}},
        {"usc-ict-lowres-probulator/grace.hdr",
         256,
         128,
         {{0, 0, 0}, {3504, 2080, 1488}, {0.588299, 0.386739, 0.275851}}},
        {"usc-ict-lowres-probulator/pisa.hdr",
         256,
         128,
         {{0, 0, 0}, {3.718750, 3.937500, 3.703125}, {0.185270, 0.152428, 0.149556}}},
        {"usc-ict-lowres-probulator/uffizi.hdr",
         256,
         128,
         {{0, 0, 0}, {13.75, 13.5625, 15.875}, {1.785362, 1.755812, 2.033847}}},
        {"usc-ict-lowres-probulator/wells.hdr",
         256,
         128,
         {{0, 0, 0}, {8.25, 4.5625, 4.25}, {0.221033, 0.175790, 0.154494}}},
        {"polyhaven-bevy/spiaggia_di_mondello_1k.hdr",
         1024,
         512,
         {{0.007019, 0.008850, 0.009888}, {68096, 72704, 61952}, {0.659542, 0.679132, 0.720520}}},
    };
    constexpr double kPrinted = 0.5e-6 + 1e-9;  // half a unit in the 6th printed decimal
    for (const Want& w : wants) {
        auto img = readImage(root + w.file);
        ASSERT_TRUE(img) << w.file << ": " << img.error().message;
        EXPECT_EQ(img->width, w.w);
        EXPECT_EQ(img->height, w.h);
        const Stats s = statsOf(*img);
        for (int c = 0; c < 3; ++c) {
            EXPECT_NEAR(s.mn[c], w.s.mn[c], kPrinted) << w.file << " min " << c;
            EXPECT_NEAR(s.mx[c], w.s.mx[c], kPrinted) << w.file << " max " << c;
            EXPECT_NEAR(s.avg[c], w.s.avg[c], kPrinted) << w.file << " avg " << c;
        }
    }
}

}  // namespace
}  // namespace probe
