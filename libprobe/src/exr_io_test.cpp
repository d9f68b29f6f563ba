// SPDX-License-Identifier: Apache-2.0
// Tests of the OpenEXR writer/reader and the atomic outputs. Written files are read back with
// OpenEXR directly (an independent oracle for the writer).
#include "exr_io.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <unistd.h>

#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfMatrixAttribute.h>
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
    img.zip_compression = false;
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

TEST(ExrIoWrite, AtomicFileSetCommitFailureNamesTarget) {
    const std::string dir = scratch("fileset_fail");
    AtomicFileSet set;
    std::string a = set.add(dir + "/missing/a.exr");  // its directory does not exist
    Status st = set.commit();                          // nothing was written: rename fails
    ASSERT_FALSE(st);
    EXPECT_EQ(st.error().code, ErrorCode::OutputFailed);
    EXPECT_EQ(st.error().path, dir + "/missing/a.exr");
}

}  // namespace
}  // namespace probe
