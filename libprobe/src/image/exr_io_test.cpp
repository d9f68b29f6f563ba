// SPDX-License-Identifier: Apache-2.0
// Tests of the OpenEXR writer/reader and the atomic outputs. Written files are read back with
// OpenEXR directly (an independent oracle for the writer).
#include "image/exr_io.h"
#include "image/oiio_loader.h"
#include "core/plugin_loader_test_util.h"

#include <cmath>
#include <cstdio>
#include <algorithm>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <cstdint>
#include <cstdlib>

#include <gtest/gtest.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMatrixAttribute.h>
#include <ImfMultiPartOutputFile.h>
#include <ImfOutputFile.h>
#include <ImfOutputPart.h>
#include <ImfPartType.h>
#include <ImfTiledOutputFile.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <glm/gtc/matrix_transform.hpp>

#include <probe/image_io.h>

namespace fs = std::filesystem;

namespace probe {
namespace {

// A fresh scratch directory under the build tree, one per test.
std::string scratch(const std::string& name) {
    fs::path dir = fs::path(PROBE_BUILD_DIR) / "test_scratch" / "exr_io" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

int countEntries(const std::string& dir) {
    int n = 0;
    for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
    return n;
}

// A small RGB image with distinct, exactly representable values per channel and pixel.
ExrImage rampImage(int w, int h) {
    ExrImage img;
    img.width = w;
    img.height = h;
    img.channel_names = {"R", "G", "B"};
    img.data.assign(3, std::vector<float>(size_t(w) * h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) img.data[c][size_t(y) * w + x] = float(c * 1000 + y * w + x) * 0.25f;
    return img;
}

TEST(ExrIoWrite, RoundTripValuesAndAttributesThroughOpenExr) {
    const std::string dir = scratch("roundtrip");
    const std::string path = dir + "/out.exr";
    ExrImage img = rampImage(7, 5);
    img.string_attributes["probe:layout"] = "latlong";
    img.float_attributes["probe:scale"] = 1.5f;
    glm::mat4 m = glm::translate(glm::mat4(1.0f), glm::vec3(1.0f, 2.0f, 3.0f));
    m[0][1] = 0.5f;  // column 0, row 1: makes the matrix non-symmetric
    img.m44f_attributes["worldToNDC"] = m;
    img.envmap = 0;
    ASSERT_TRUE(writeExrAtomic(path, img));
    EXPECT_EQ(countEntries(dir), 1);  // no temporary left

    Imf::InputFile in(path.c_str());
    const Imf::Header& h = in.header();
    EXPECT_EQ(h.compression(), Imf::ZIP_COMPRESSION);
    const Imath::Box2i dw = h.dataWindow();
    ASSERT_EQ(dw.max.x - dw.min.x + 1, 7);
    ASSERT_EQ(dw.max.y - dw.min.y + 1, 5);
    for (const char* name : {"R", "G", "B"}) {
        const Imf::Channel* ch = h.channels().findChannel(name);
        ASSERT_NE(ch, nullptr) << name;
        EXPECT_EQ(ch->type, Imf::FLOAT);
    }
    std::vector<float> planes[3];
    Imf::FrameBuffer fb;
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < 3; ++c) {
        planes[c].resize(35);
        fb.insert(names[c], Imf::Slice(Imf::FLOAT, (char*)planes[c].data(), sizeof(float), sizeof(float) * 7));
    }
    in.setFrameBuffer(fb);
    in.readPixels(0, 4);
    for (int c = 0; c < 3; ++c)
        for (size_t i = 0; i < 35; ++i) EXPECT_EQ(planes[c][i], img.data[c][i]) << c << " " << i;

    const auto* s = h.findTypedAttribute<Imf::StringAttribute>("probe:layout");
    ASSERT_NE(s, nullptr);
    EXPECT_EQ(s->value(), "latlong");
    const auto* f = h.findTypedAttribute<Imf::FloatAttribute>("probe:scale");
    ASSERT_NE(f, nullptr);
    EXPECT_EQ(f->value(), 1.5f);
    ASSERT_TRUE(Imf::hasEnvmap(h));
    EXPECT_EQ(Imf::envmap(h), Imf::ENVMAP_LATLONG);
    ASSERT_TRUE(Imf::hasWorldToNDC(h));
    const Imath::M44f& w = Imf::worldToNDC(h);
    // Verbatim copy: Imath x[i][j] == glm m[i][j] (glm column i, row j). The translation sits
    // in x[3][0..2] (Imath row vectors) exactly where glm keeps it (column 3).
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) EXPECT_EQ(w.x[i][j], m[i][j]) << i << j;
    EXPECT_EQ(w.x[3][0], 1.0f);
    EXPECT_EQ(w.x[3][2], 3.0f);
    // Imath applies it as a row vector: the origin maps to the translation.
    Imath::V3f p = Imath::V3f(0, 0, 0) * w;
    EXPECT_EQ(p, Imath::V3f(1, 2, 3));
}

TEST(ExrIoWrite, DepthChannelUncompressedWithoutEnvmap) {
    const std::string dir = scratch("depth");
    const std::string path = dir + "/z.exr";
    ExrImage img;
    img.width = 3;
    img.height = 2;
    img.channel_names = {"Z"};
    img.data = {{0.f, 0.25f, 0.5f, 0.75f, 1.f, -2.f}};
    img.compression = ExrCompression::None;
    ASSERT_TRUE(writeExr(path, img));
    Imf::InputFile in(path.c_str());
    EXPECT_EQ(in.header().compression(), Imf::NO_COMPRESSION);
    EXPECT_FALSE(Imf::hasEnvmap(in.header()));
    std::vector<float> z(6);
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, (char*)z.data(), sizeof(float), sizeof(float) * 3));
    in.setFrameBuffer(fb);
    in.readPixels(0, 1);
    EXPECT_EQ(z, img.data[0]);
}

TEST(ExrIoWrite, MissingDirectoryIsOutputFailedWithTargetPath) {
    const std::string dir = scratch("missingdir");
    const std::string path = dir + "/no/such/dir/out.exr";
    Status st = writeExrAtomic(path, rampImage(2, 1));
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::OutputFailed);
    EXPECT_EQ(st.error().path, path);
    EXPECT_EQ(st.error().message, "cannot write: No such file or directory");
    Status st2 = writeTextAtomic(path, "x");
    ASSERT_FALSE(st2);
    EXPECT_EQ(st2.error().code, ErrorCode::OutputFailed);
    EXPECT_EQ(countEntries(dir), 0);
}

TEST(ExrIoWrite, ReadOnlyDirectoryLeavesNoFiles) {
    if (::geteuid() == 0) GTEST_SKIP() << "root ignores directory permissions";
    const std::string dir = scratch("readonly");
    fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
    Status st = writeTextAtomic(dir + "/a.txt", "hello");
    fs::permissions(dir, fs::perms::owner_all);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().message, "cannot write: Permission denied");
    EXPECT_EQ(countEntries(dir), 0);
}

TEST(ExrIoWrite, InvalidImageIsRefusedAndLeavesNoTemporary) {
    const std::string dir = scratch("invalid");
    ExrImage img = rampImage(4, 4);
    img.data[1].pop_back();
    Status st = writeExrAtomic(dir + "/bad.exr", img);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
    EXPECT_EQ(countEntries(dir), 0);
}

TEST(ExrIoWrite, CompressionAndThreadsAreWrittenOrRefused) {
    const std::string dir = scratch("codecs");
    // Every name parses to its codec and back; the header says the codec that was asked for.
    const Imf::Compression imf[] = {Imf::NO_COMPRESSION,  Imf::RLE_COMPRESSION,  Imf::ZIPS_COMPRESSION,
                                    Imf::ZIP_COMPRESSION, Imf::PIZ_COMPRESSION,  Imf::PXR24_COMPRESSION,
                                    Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION, Imf::DWAA_COMPRESSION,
                                    Imf::DWAB_COMPRESSION};
    for (std::size_t k = 0; k < kExrCompressionNames.size(); ++k) {
        const auto c = parseExrCompression(kExrCompressionNames[k]);
        ASSERT_TRUE(c.has_value()) << kExrCompressionNames[k];
        EXPECT_EQ(exrCompressionName(*c), kExrCompressionNames[k]);
        ExrImage img = rampImage(8, 40);
        img.compression = *c;
        img.threads = int(k % 3);  // 0 (all cores), 1, 2
        const std::string path = dir + "/" + std::string(kExrCompressionNames[k]) + ".exr";
        ASSERT_TRUE(writeExr(path, img)) << path;
        EXPECT_EQ(Imf::InputFile(path.c_str()).header().compression(), imf[k]) << path;
    }
    EXPECT_FALSE(parseExrCompression("ZIP").has_value());
    EXPECT_FALSE(parseExrCompression("").has_value());
    ExrImage bad = rampImage(2, 2);
    bad.compression = ExrCompression(10);
    Status st = writeExr(dir + "/bad.exr", bad);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
    bad = rampImage(2, 2);
    bad.threads = -2;
    st = writeExr(dir + "/bad.exr", bad);
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::InvalidArgument);
    EXPECT_FALSE(fs::exists(dir + "/bad.exr"));
}

TEST(ExrIoWrite, TextAtomicReplacesExistingFile) {
    const std::string dir = scratch("text");
    const std::string path = dir + "/a.json";
    ASSERT_TRUE(writeTextAtomic(path, "old"));
    ASSERT_TRUE(writeTextAtomic(path, std::string("new\0content", 11)));
    std::ifstream f(path, std::ios::binary);
    std::string s((std::istreambuf_iterator<char>(f)), {});
    EXPECT_EQ(s, std::string("new\0content", 11));
    EXPECT_EQ(countEntries(dir), 1);
}

TEST(ExrIoWrite, TemporaryNamesAreBesideTargetAndDistinct) {
    const std::string t1 = detail::temporaryPathFor("/a/b/out.exr");
    const std::string t2 = detail::temporaryPathFor("/a/b/out.exr");
    EXPECT_NE(t1, t2);
    EXPECT_EQ(t1.rfind("/a/b/out.exr.", 0), 0u);
    EXPECT_EQ(t1.substr(t1.size() - 4), ".tmp");
}

TEST(ExrIoWrite, AtomicFileSetCommitsAllOrLeavesNothing) {
    const std::string dir = scratch("fileset");
    {
        AtomicFileSet set;
        std::string a = set.add(dir + "/a.exr");
        std::string b = set.add(dir + "/b.txt");
        EXPECT_EQ(fs::path(a).parent_path(), fs::path(dir));
        ASSERT_TRUE(writeExr(a, rampImage(2, 2)));
        std::ofstream(b) << "b";
        EXPECT_FALSE(fs::exists(dir + "/a.exr"));
        ASSERT_TRUE(set.commit());
    }
    EXPECT_TRUE(fs::exists(dir + "/a.exr"));
    EXPECT_TRUE(fs::exists(dir + "/b.txt"));
    EXPECT_EQ(countEntries(dir), 2);
    {
        AtomicFileSet set;  // abandoned (e.g. a later step failed): temporaries removed
        std::string c = set.add(dir + "/c.exr");
        ASSERT_TRUE(writeExr(c, rampImage(2, 2)));
        EXPECT_EQ(countEntries(dir), 3);
    }
    EXPECT_EQ(countEntries(dir), 2);
    EXPECT_FALSE(fs::exists(dir + "/c.exr"));
}

// One folder named two ways in one set (relative and absolute, as a build step's depfile and its
// outputs are) is locked once at commit: a second lock of the same folder would wait forever.
TEST(ExrIoWrite, AtomicFileSetOneFolderNamedTwoWaysCommits) {
    const std::string dir = scratch("twonames");
    const fs::path cwd = fs::current_path();
    fs::current_path(fs::path(dir).parent_path());
    {
        AtomicFileSet set;
        std::ofstream(set.add(fs::path(dir).filename().string() + "/rel.txt")) << "r";
        std::ofstream(set.add(dir + "/abs.txt")) << "a";
        EXPECT_TRUE(set.commit());
    }
    fs::current_path(cwd);
    EXPECT_TRUE(fs::exists(dir + "/rel.txt"));
    EXPECT_TRUE(fs::exists(dir + "/abs.txt"));
}

TEST(ExrIoWrite, AtomicFileSetCommitFailureNamesTarget) {
    const std::string dir = scratch("fileset_fail");
    AtomicFileSet set;
    std::string a = set.add(dir + "/missing/a.exr");  // its directory does not exist
    Status st = set.commit();                         // nothing was written: rename fails
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::OutputFailed);
    EXPECT_EQ(st.error().path, dir + "/missing/a.exr");
}

// ---------------------------------------------------------------------------------------------
// Reader

// Writes an EXR directly with OpenEXR (independent of probe's writer): channels given as
// name -> function of (x, y) in data-window-relative coordinates, stored as `type`.
struct TestChannel {
    std::string name;
    float (*value)(int x, int y);
};

float valR(int x, int y) { return float(x) + 0.5f * float(y); }
float valG(int x, int y) { return 100.0f + float(x * y); }
float valB(int x, int y) { return -float(x) - 2.0f * float(y); }
float valY(int x, int y) { return 0.25f * float(x + 3 * y); }

void writeWithOpenExr(const std::string& path, const Imath::Box2i& dw, const std::vector<TestChannel>& chans,
                      Imf::PixelType type, Imf::Compression comp, bool tiled,
                      const std::function<void(Imf::Header&)>& extra = {}) {
    const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
    Imf::Header header(dw, dw);
    header.compression() = comp;
    if (extra) extra(header);
    std::vector<std::vector<float>> fplanes(chans.size(), std::vector<float>(size_t(w) * h));
    std::vector<std::vector<half>> hplanes(chans.size(), std::vector<half>(size_t(w) * h));
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < chans.size(); ++c) {
        header.channels().insert(chans[c].name, Imf::Channel(type));
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                fplanes[c][size_t(y) * w + x] = chans[c].value(x, y);
                hplanes[c][size_t(y) * w + x] = half(chans[c].value(x, y));
            }
        char* base = type == Imf::FLOAT ? (char*)fplanes[c].data() : (char*)hplanes[c].data();
        const size_t es = type == Imf::FLOAT ? sizeof(float) : sizeof(half);
        fb.insert(chans[c].name, Imf::Slice::Make(type, base, dw, es, es * w));
    }
    if (tiled) {
        header.setTileDescription(Imf::TileDescription(4, 3, Imf::ONE_LEVEL));
        Imf::TiledOutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
    } else {
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(fb);
        out.writePixels(h);
    }
}

// Reads the whole image in chunks of `chunk` rows through the streaming API.
Result<std::vector<float>> readChunked(const std::string& path, int chunk, const ReadOptions& opt = {}) {
    auto r = openImage(path, opt);
    if (!r) return r.error();
    const ImageInfo& info = (*r)->info();
    std::vector<float> all(size_t(info.width) * info.height * 3, -999.0f);
    for (int y = 0; y < info.height; y += chunk) {
        const int n = std::min(chunk, info.height - y);
        if (Status st = (*r)->readRows(y, n, all.data() + size_t(y) * info.width * 3); !st) return st.error();
    }
    return all;
}

void expectRgb(const std::vector<float>& rgb, int w, int h, float (*fr)(int, int), float (*fg)(int, int),
               float (*fb)(int, int), float tol = 0.0f) {
    ASSERT_EQ(rgb.size(), size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* p = &rgb[(size_t(y) * w + x) * 3];
            EXPECT_NEAR(p[0], fr(x, y), tol) << x << "," << y;
            EXPECT_NEAR(p[1], fg(x, y), tol) << x << "," << y;
            EXPECT_NEAR(p[2], fb(x, y), tol) << x << "," << y;
        }
}

// half has 11 significant bits: the test values (< 2048 in magnitude, multiples of 0.25 below
// 512) are exact in half, so the half path is compared exactly too.
constexpr float kExact = 0.0f;

TEST(ExrIoRead, ProbeWriterRoundTripAndHints) {
    const std::string dir = scratch("read_roundtrip");
    ExrImage img = rampImage(6, 3);
    img.string_attributes["probe:layout"] = "latlong";
    img.string_attributes["probe:latlongConvention"] = "gltf";
    img.envmap = 1;
    ASSERT_TRUE(writeExrAtomic(dir + "/a.exr", img));
    auto r = readImage(dir + "/a.exr");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->width, 6);
    EXPECT_EQ(r->height, 3);
    EXPECT_EQ(r->info.format, "exr");
    EXPECT_EQ(r->info.file_channels, 3);
    EXPECT_EQ(r->info.colorspace, "lin_rec709");
    EXPECT_EQ(r->info.hints.probe_layout, "latlong");
    EXPECT_EQ(r->info.hints.probe_convention, "gltf");
    EXPECT_EQ(r->info.hints.exr_envmap, 1);
    EXPECT_FALSE(r->info.chromaticities.has_value());
    for (int i = 0; i < 18; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(r->rgb[size_t(i) * 3 + c], img.data[c][i]);
}

TEST(ExrIoRead, EveryCompressionScanlineAndTiledHalfAndFloatWithDataWindow) {
    const std::string dir = scratch("read_matrix");
    // A data window that does not start at the origin: rows are data-window rows, top first.
    const Imath::Box2i dw(Imath::V2i(-3, 5), Imath::V2i(9, 14));  // 13 x 10
    const std::vector<TestChannel> rgba = {{"R", valR}, {"G", valG}, {"B", valB}, {"A", valY}};
    int n = 0;
    for (Imf::Compression comp :
         {Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION, Imf::PIZ_COMPRESSION,
          Imf::PXR24_COMPRESSION, Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION, Imf::DWAA_COMPRESSION}) {
        for (Imf::PixelType type : {Imf::HALF, Imf::FLOAT}) {
            for (bool tiled : {false, true}) {
                // Lossy codecs: PXR24 rounds float to 24 bits (exact for these small values,
                // it keeps 15 mantissa bits); B44/DWA are lossy on half data, so only check
                // that they decode, to a loose bound (values < 1000, B44 error ≪ 1%).
                const bool lossy =
                    comp == Imf::B44_COMPRESSION || comp == Imf::B44A_COMPRESSION || comp == Imf::DWAA_COMPRESSION;
                const std::string path = dir + "/m" + std::to_string(n++) + ".exr";
                writeWithOpenExr(path, dw, rgba, type, comp, tiled);
                auto rows = readChunked(path, 3);
                ASSERT_TRUE(rows) << rows.error().message;
                expectRgb(*rows, 13, 10, valR, valG, valB, lossy ? 2.0f : kExact);
            }
        }
    }
}

TEST(ExrIoRead, LayerSelectionAndGrey) {
    const std::string dir = scratch("read_layers");
    const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(4, 3));
    // No root RGB: the default is the first layer alphabetically with R,G,B.
    writeWithOpenExr(dir + "/layers.exr", dw,
                     {{"diffuse.R", valR},
                      {"diffuse.G", valG},
                      {"diffuse.B", valB},
                      {"spec.R", valB},
                      {"spec.G", valR},
                      {"spec.B", valG},
                      {"depth.Z", valY}},
                     Imf::FLOAT, Imf::ZIP_COMPRESSION, false);
    auto def = readChunked(dir + "/layers.exr", 2);
    ASSERT_TRUE(def) << def.error().message;
    expectRgb(*def, 5, 4, valR, valG, valB);
    ReadOptions opt;
    opt.channels = "spec";
    auto spec = readChunked(dir + "/layers.exr", 4, opt);
    ASSERT_TRUE(spec) << spec.error().message;
    expectRgb(*spec, 5, 4, valB, valR, valG);
    opt.channels = "depth.Z";  // a single channel, replicated to RGB
    auto z = readChunked(dir + "/layers.exr", 1, opt);
    ASSERT_TRUE(z) << z.error().message;
    expectRgb(*z, 5, 4, valY, valY, valY);
    opt.channels = "nosuch";
    auto bad = openImage(dir + "/layers.exr", opt);
    ASSERT_FALSE(bad);
    EXPECT_EQ(bad.error().code, ErrorCode::InputInvalid);
    EXPECT_NE(bad.error().message.find("no such layer"), std::string::npos) << bad.error().message;

    // A luminance-only file reads as grey RGB.
    writeWithOpenExr(dir + "/y.exr", dw, {{"Y", valY}}, Imf::HALF, Imf::PIZ_COMPRESSION, false);
    auto y = readChunked(dir + "/y.exr", 3);
    ASSERT_TRUE(y) << y.error().message;
    expectRgb(*y, 5, 4, valY, valY, valY);

    // Only a depth channel: no default choice, and the message lists what is there.
    writeWithOpenExr(dir + "/z.exr", dw, {{"Z", valY}}, Imf::FLOAT, Imf::ZIP_COMPRESSION, false);
    auto zr = openImage(dir + "/z.exr");
    ASSERT_FALSE(zr);
    EXPECT_EQ(zr.error().code, ErrorCode::InputInvalid);
    EXPECT_EQ(zr.error().message, "no R,G,B or Y channels (channels: Z)");
    EXPECT_EQ(zr.error().hint, ErrorHint::Channels);
}

TEST(ExrIoRead, MultiPartSelection) {
    const std::string dir = scratch("read_multipart");
    const std::string path = dir + "/mp.exr";
    const int w = 4, h = 3;
    std::vector<Imf::Header> headers;
    for (int p = 0; p < 2; ++p) {
        Imf::Header hd(w, h);
        hd.setName(p == 0 ? "depth" : "beauty");
        hd.setType(Imf::SCANLINEIMAGE);
        if (p == 0) {
            hd.channels().insert("Z", Imf::Channel(Imf::FLOAT));
        } else {
            for (const char* c : {"R", "G", "B"}) hd.channels().insert(c, Imf::Channel(Imf::FLOAT));
        }
        headers.push_back(hd);
    }
    {
        Imf::MultiPartOutputFile out(path.c_str(), headers.data(), 2);
        std::vector<float> z(w * h), r(w * h), g(w * h), b(w * h);
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                z[y * w + x] = valY(x, y);
                r[y * w + x] = valR(x, y);
                g[y * w + x] = valG(x, y);
                b[y * w + x] = valB(x, y);
            }
        Imf::OutputPart p0(out, 0), p1(out, 1);
        Imf::FrameBuffer f0, f1;
        f0.insert("Z", Imf::Slice(Imf::FLOAT, (char*)z.data(), 4, 4 * w));
        f1.insert("R", Imf::Slice(Imf::FLOAT, (char*)r.data(), 4, 4 * w));
        f1.insert("G", Imf::Slice(Imf::FLOAT, (char*)g.data(), 4, 4 * w));
        f1.insert("B", Imf::Slice(Imf::FLOAT, (char*)b.data(), 4, 4 * w));
        p0.setFrameBuffer(f0);
        p0.writePixels(h);
        p1.setFrameBuffer(f1);
        p1.writePixels(h);
    }
    auto def = readChunked(path, 2);  // the first part with RGB: part 1
    ASSERT_TRUE(def) << def.error().message;
    expectRgb(*def, w, h, valR, valG, valB);
    ReadOptions opt;
    opt.channels = "part:0";
    auto p0 = openImage(path, opt);
    ASSERT_FALSE(p0);  // part 0 has only Z
    EXPECT_EQ(p0.error().code, ErrorCode::InputInvalid);
    opt.channels = "beauty";  // by part name
    auto named = readChunked(path, 3, opt);
    ASSERT_TRUE(named) << named.error().message;
    expectRgb(*named, w, h, valR, valG, valB);
    opt.channels = "Z";  // a channel of part 0, as grey
    auto z = readChunked(path, 3, opt);
    ASSERT_TRUE(z) << z.error().message;
    expectRgb(*z, w, h, valY, valY, valY);
    opt.channels = "part:7";
    auto p7 = openImage(path, opt);
    ASSERT_FALSE(p7);
    EXPECT_EQ(p7.error().message, "layer or part 'part:7': the file has 2 part(s), numbered from 0");
    EXPECT_EQ(p7.error().hint, ErrorHint::Channels);
}

TEST(ExrIoRead, ChromaticitiesAndMaxPixels) {
    const std::string dir = scratch("read_chroma");
    const std::string path = dir + "/c.exr";
    const Imf::Chromaticities ap1(Imath::V2f(0.713f, 0.293f), Imath::V2f(0.165f, 0.830f), Imath::V2f(0.128f, 0.044f),
                                  Imath::V2f(0.32168f, 0.33767f));
    writeWithOpenExr(path, Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(6, 4)), {{"R", valR}, {"G", valG}, {"B", valB}},
                     Imf::HALF, Imf::ZIP_COMPRESSION, false, [&](Imf::Header& h) { Imf::addChromaticities(h, ap1); });
    auto r = openImage(path);
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_TRUE((*r)->info().chromaticities.has_value());
    const std::array<float, 8> want = {0.713f, 0.293f, 0.165f, 0.830f, 0.128f, 0.044f, 0.32168f, 0.33767f};
    EXPECT_EQ(*(*r)->info().chromaticities, want);
    ReadOptions opt;
    opt.max_pixels = 34;
    auto big = openImage(path, opt);
    ASSERT_FALSE(big);
    EXPECT_EQ(big.error().code, ErrorCode::InputInvalid);
    EXPECT_EQ(big.error().message, "image is 7x5 = 35 pixels, more than the limit of 34");
    EXPECT_EQ(big.error().hint, ErrorHint::MaxPixels);
    opt.max_pixels = 35;
    EXPECT_TRUE(openImage(path, opt));
}

TEST(ExrIoRead, BadFilesGiveErrorsNotCrashes) {
    const std::string dir = scratch("read_bad");
    auto missing = openImage(dir + "/nope.exr");
    ASSERT_FALSE(missing);
    EXPECT_EQ(missing.error().code, ErrorCode::InputUnreadable);
    EXPECT_EQ(missing.error().message, "no such file");
    EXPECT_EQ(missing.error().path, dir + "/nope.exr");

    std::ofstream(dir + "/empty.exr").close();
    auto empty = openImage(dir + "/empty.exr");
    ASSERT_FALSE(empty);
    EXPECT_EQ(empty.error().code, ErrorCode::InputUnreadable);
    EXPECT_EQ(empty.error().message, "file is empty");

    std::ofstream(dir + "/text.exr") << "this is not an image\n";
    auto text = openImage(dir + "/text.exr");
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, ErrorCode::InputUnreadable);

    // Truncations at every eighth byte of a real file: each must fail cleanly at open or
    // while reading, never crash (ASan CI runs this too).
    ExrImage img = rampImage(16, 16);
    ASSERT_TRUE(writeExr(dir + "/full.exr", img));
    std::ifstream f(dir + "/full.exr", std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(f)), {});
    int failures = 0;
    for (size_t len = 4; len < bytes.size(); len += 8) {
        const std::string p = dir + "/trunc.exr";
        std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(len));
        auto rows = readChunked(p, 5);
        if (!rows) {
            ++failures;
            EXPECT_EQ(rows.error().code, ErrorCode::InputUnreadable) << len << ": " << rows.error().message;
            EXPECT_EQ(rows.error().message.find('\n'), std::string::npos);
            EXPECT_EQ(rows.error().message.find(p), std::string::npos) << rows.error().message;  // path not repeated
        }
    }
    // Every strict prefix lacks pixel data, so each one is an error.
    EXPECT_EQ(failures, int((bytes.size() - 4 + 7) / 8));
}

TEST(ExrIoRead, SharedDataGraceLatlongMatchesInventory) {
    const std::string path =
        std::string(PROBE_SHARED_DATA_DIR) + "/envmaps/debevec-grace-latlong-pbrtv2/grace_latlong.exr";
    if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
    auto img = readChunked(path, 37);  // an odd chunk size on purpose
    ASSERT_TRUE(img) << img.error().message;
    // INVENTORY.txt (iinfo --stats): 1024 x 512 half; values printed with 6 decimals.
    const double want_min[3] = {0.000043, 0.000007, 0.000022};
    const double want_max[3] = {18.375000, 15.070312, 6.894531};
    const double want_avg[3] = {0.019609, 0.011768, 0.015712};
    constexpr double kPrinted = 0.5e-6 + 1e-9;  // half a unit of the 6th decimal
    double mn[3] = {1e30, 1e30, 1e30}, mx[3] = {-1e30, -1e30, -1e30}, sum[3] = {0, 0, 0};
    const size_t n = img->size() / 3;
    ASSERT_EQ(n, 1024u * 512u);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = (*img)[i * 3 + c];
            mn[c] = std::min(mn[c], v);
            mx[c] = std::max(mx[c], v);
            sum[c] += v;
        }
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(mn[c], want_min[c], kPrinted) << c;
        EXPECT_NEAR(mx[c], want_max[c], kPrinted) << c;
        EXPECT_NEAR(sum[c] / double(n), want_avg[c], kPrinted) << c;
    }
}

// ---------------------------------------------------------------------------------------------
// The OpenImageIO plugin

bool mapsOpenImageIo() { return test::mapsLibrary("libOpenImageIO"); }

TEST(ImageIoPlugin, ExrAndHdrReadingNeverMapsOpenImageIo) {
    if (detail::oiioPluginLoaded()) {
        // Another test of this process loaded the plugin already: check in a fresh process.
        EXPECT_EQ(test::runSelf("ImageIoPlugin.ExrAndHdrReadingNeverMapsOpenImageIo"), 0);
        return;
    }
    // This binary must not link OpenImageIO itself (≈0.45 s per test process, NOTES-deps.md).
    ASSERT_FALSE(mapsOpenImageIo()) << "the unit-test binary links OpenImageIO";
    const std::string dir = scratch("no_oiio");
    ASSERT_TRUE(writeExr(dir + "/a.exr", rampImage(4, 2)));
    std::ofstream(dir + "/b.hdr", std::ios::binary) << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 1 +X 1\n"
                                                    << std::string("\x10\x20\x30\x88", 4);
    std::ofstream(dir + "/c.pfm", std::ios::binary) << "Pf\n1 1\n-1\n" << std::string(4, '\0');
    EXPECT_TRUE(readImage(dir + "/a.exr"));
    EXPECT_TRUE(readImage(dir + "/b.hdr"));
    EXPECT_TRUE(readImage(dir + "/c.pfm"));
    EXPECT_FALSE(readImage(dir + "/missing.png"));  // a missing file is refused before any plugin
    EXPECT_FALSE(detail::oiioPluginLoaded());
    EXPECT_FALSE(mapsOpenImageIo());
}

TEST(ImageIoPlugin, CandidateOrder) {
    ::setenv("PROBE_PLUGIN_PATH", "/opt/a:/opt/b/custom.so", 1);
    const std::vector<std::string> c = detail::oiioPluginCandidates();
    ::unsetenv("PROBE_PLUGIN_PATH");
    ASSERT_EQ(c.size(), 6u);
    EXPECT_EQ(c[0], "/opt/a/probe_oiio.so");
    EXPECT_EQ(c[1], "/opt/b/custom.so");
    const std::string exe_dir = fs::read_symlink("/proc/self/exe").parent_path().string();
    EXPECT_EQ(c[2], exe_dir + "/probe_oiio.so");
    EXPECT_EQ(c[3], exe_dir + "/../lib/probe_oiio.so");
    EXPECT_EQ(c[4], exe_dir + "/" PROBE_PLUGIN_RELATIVE_DIR "/probe_oiio.so");
    EXPECT_EQ(c.back(), std::string(PROBE_BUILD_DIR) + "/lib/probe_oiio.so");
}

// CRC-32 (ISO 3309, as PNG chunks use) and Adler-32 (RFC 1950), for the hand-made PNG.
uint32_t crc32(const std::string& s) {
    uint32_t c = 0xffffffffu;
    for (unsigned char b : s) {
        c ^= b;
        for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
}
uint32_t adler32(const std::string& s) {
    uint32_t a = 1, b = 0;
    for (unsigned char x : s) {
        a = (a + x) % 65521;
        b = (b + a) % 65521;
    }
    return (b << 16) | a;
}
std::string be32(uint32_t v) { return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)}; }
std::string pngChunk(const std::string& type, const std::string& data) {
    return be32(uint32_t(data.size())) + type + data + be32(crc32(type + data));
}

// A 3x2 8-bit RGB PNG (PNG spec, W3C 2003): rows with filter byte 0, one stored (uncompressed)
// deflate block inside a zlib stream.
std::string tinyPng(const unsigned char (&rgb)[2][3][3]) {
    std::string raw;
    for (int y = 0; y < 2; ++y) {
        raw += '\0';
        for (int x = 0; x < 3; ++x)
            for (int c = 0; c < 3; ++c) raw += char(rgb[y][x][c]);
    }
    const uint16_t len = uint16_t(raw.size());
    std::string z = std::string{char(0x78), char(0x01), char(0x01)} + char(len & 255) + char(len >> 8) +
                    char(~len & 255) + char((~len >> 8) & 255) + raw + be32(adler32(raw));
    const std::string ihdr = be32(3) + be32(2) + std::string{8, 2, 0, 0, 0};  // 8-bit, RGB
    return std::string("\x89PNG\r\n\x1a\n", 8) + pngChunk("IHDR", ihdr) + pngChunk("IDAT", z) + pngChunk("IEND", "");
}

bool pluginBuilt() { return fs::exists(std::string(PROBE_BUILD_DIR) + "/lib/probe_oiio.so"); }

TEST(ImageIoPlugin, PngThroughThePlugin) {
    if (!pluginBuilt()) GTEST_SKIP() << "probe_oiio not built (no OpenImageIO)";
    const std::string dir = scratch("png");
    const unsigned char px[2][3][3] = {{{0, 255, 51}, {102, 153, 204}, {1, 2, 3}},
                                       {{255, 255, 255}, {0, 0, 0}, {128, 64, 32}}};
    std::ofstream(dir + "/t.png", std::ios::binary) << tinyPng(px);
    auto img = readImage(dir + "/t.png");
    ASSERT_TRUE(img) << img.error().message;
    EXPECT_TRUE(detail::oiioPluginLoaded());
    EXPECT_EQ(img->info.format, "oiio:png");
    EXPECT_TRUE(img->info.ldr);
    EXPECT_EQ(img->info.colorspace, "srgb_texture");  // still encoded: color.h linearises
    EXPECT_EQ(img->width, 3);
    EXPECT_EQ(img->height, 2);
    constexpr float kUint8ToFloat = 1e-7f;  // OIIO converts v -> v / 255 in float
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 3; ++x)
            for (int c = 0; c < 3; ++c)
                EXPECT_NEAR(img->rgb[(size_t(y) * 3 + x) * 3 + c], px[y][x][c] / 255.0f, kUint8ToFloat) << x << y << c;

    // A text file named .exr: a clear error through the plugin as well.
    std::ofstream(dir + "/text.exr") << "hello\n";
    auto text = readImage(dir + "/text.exr");
    ASSERT_FALSE(text);
    EXPECT_EQ(text.error().code, ErrorCode::InputUnreadable);
    EXPECT_EQ(text.error().message.rfind("not an EXR, Radiance HDR or PFM file, and no other reader recognises it", 0),
              0u)
        << text.error().message;
    // A corrupt PNG (IDAT cut): an error, never a crash. Not under LeakSanitizer: OpenImageIO
    // 2.4 leaks its error string when libpng longjmps out of PNGInput's read callback.
#if defined(__SANITIZE_ADDRESS__)
    constexpr bool kLeakChecked = true;
#elif defined(__has_feature)
    constexpr bool kLeakChecked = __has_feature(address_sanitizer);
#else
    constexpr bool kLeakChecked = false;
#endif
    if (!kLeakChecked) {
        std::string bad = tinyPng(px);
        bad.resize(bad.size() - 30);
        std::ofstream(dir + "/bad.png", std::ios::binary) << bad;
        auto b = readImage(dir + "/bad.png");
        ASSERT_FALSE(b);
        EXPECT_EQ(b.error().code, ErrorCode::InputUnreadable);
    }
}

TEST(ImageIoPlugin, SharedDataDdsCubeMapsMatchInventory) {
    if (!pluginBuilt()) GTEST_SKIP() << "probe_oiio not built (no OpenImageIO)";
    const std::string root = std::string(PROBE_SHARED_DATA_DIR) + "/envmaps/debevec-cross-bc6h-starsx/";
    if (!fs::exists(root)) GTEST_SKIP() << "shared data absent: " << root;
    struct Want {
        const char* file;
        int w;
        double avg[3];
    } wants[] = {
        {"galileo_cross.dds", 256, {1.411112, 1.029055, 0.950635}},
        {"grace_cross.dds", 256, {2.942324, 1.682956, 2.054948}},
        {"rnl_cross.dds", 256, {1.068334, 1.203105, 1.275361}},
        {"stpeters_cross.dds", 256, {0.954278, 0.671604, 0.581474}},
        {"uffizi_cross.dds", 512, {0.758109, 0.731708, 0.826627}},
    };
    constexpr double kPrinted = 0.5e-6 + 1e-9;  // INVENTORY.txt prints 6 decimals
    for (const Want& w : wants) {
        auto img = readImage(root + w.file);
        ASSERT_TRUE(img) << w.file << ": " << img.error().message;
        EXPECT_EQ(img->width, w.w);
        EXPECT_EQ(img->height, 6 * w.w);
        EXPECT_EQ(img->info.format, "oiio:dds");
        EXPECT_FALSE(img->info.ldr);
        EXPECT_EQ(img->info.hints.textureformat, "CubeFace Environment");
        EXPECT_TRUE(img->info.hints.dds_cubemap);
        double sum[3] = {0, 0, 0};
        const size_t n = img->rgb.size() / 3;
        for (size_t i = 0; i < n; ++i)
            for (int c = 0; c < 3; ++c) sum[c] += img->rgb[i * 3 + c];
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / double(n), w.avg[c], kPrinted) << w.file << " " << c;
    }
}

}  // namespace
}  // namespace probe
