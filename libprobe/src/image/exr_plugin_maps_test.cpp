// SPDX-License-Identifier: Apache-2.0
// What the on-demand plugins map, seen from a process that links libprobe but neither OpenEXR
// nor OpenColorIO (probe_unit_tests links OpenEXR for its oracles, so it cannot tell): a .hdr
// projection maps neither library; the first EXR read or write loads probe_exr.so and OpenEXR.
// The same for the real shproject CLI, through the dynamic loader's own log (LD_DEBUG=files);
// and oneTBB (probe_tbb.so) is mapped only once parallelFor really runs in parallel.
#include "image/exr_plugin.h"
#include "image/ocio_api.h"
#include "core/parallel_plugin.h"
#include "core/plugin_loader_test_util.h"

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <gtest/gtest.h>

#include <probe/env_input.h>
#include <probe/image_io.h>
#include <probe/parallel.h>

namespace fs = std::filesystem;

namespace probe {
namespace {

std::string scratch(const std::string& name) {
    const fs::path dir = fs::path(PROBE_BUILD_DIR) / "test_scratch" / "plugin_maps" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir.string();
}

// A 4x2 flat RGBE .hdr (scanlines shorter than 8 are never run-length encoded), every pixel
// the same colour; only which libraries its projection maps is asserted here.
void writeHdr(const std::string& path) {
    std::ofstream f(path, std::ios::binary);
    f << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n";
    for (int i = 0; i < 8; ++i) f << std::string("\x80\x40\x20\x81", 4);
}

bool loadedAnything() {
    return detail::exrPluginLoaded() || detail::ocioPluginLoaded() || test::mapsLibrary("libOpenEXR");
}

TEST(PluginMaps, HdrProjectionNeverMapsOpenExrThenExrLoadsIt) {
    if (loadedAnything()) {
        // Another test of this process loaded a plugin already: check in a fresh process.
        EXPECT_EQ(test::runSelf("PluginMaps.HdrProjectionNeverMapsOpenExrThenExrLoadsIt"), 0);
        return;
    }
    // $OCIO set means every conversion goes through that config (and so the OCIO plugin): the
    // default that maps nothing is the one without it.
    const char* ocio = std::getenv("OCIO");
    const std::string saved_ocio = ocio ? ocio : "";
    ::unsetenv("OCIO");
    struct Restore {
        std::string value;
        ~Restore() {
            if (!value.empty()) ::setenv("OCIO", value.c_str(), 1);
        }
    } restore{saved_ocio};
    ASSERT_FALSE(test::mapsLibrary("libOpenEXR")) << "this test binary must not link OpenEXR";
    ASSERT_FALSE(test::mapsLibrary("libOpenColorIO")) << "this test binary must not link OpenColorIO";
    const std::string dir = scratch("hdr_then_exr");
    writeHdr(dir + "/a.hdr");
    EnvInputOptions opt;
    opt.paths = {dir + "/a.hdr"};
    auto p = projectEnvironmentFile(opt);
    ASSERT_TRUE(p) << p.error().message;
    EXPECT_EQ(p->info.format, "hdr");
    for (const char* lib : {"libOpenEXR", "libIex", "libIlmThread", "libOpenColorIO", "probe_exr.so", "probe_ocio.so"})
        EXPECT_FALSE(test::mapsLibrary(lib)) << lib << " mapped by a .hdr projection";
    EXPECT_FALSE(detail::exrPluginLoaded());

    // The first EXR read loads the plugin (and OpenEXR) and reads the sample's real pixels.
    auto exr = readImage(std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.exr");
    ASSERT_TRUE(exr) << exr.error().message;
    EXPECT_EQ(exr->width, 256);
    EXPECT_EQ(exr->height, 128);
    EXPECT_TRUE(detail::exrPluginLoaded());
    EXPECT_TRUE(test::mapsLibrary("libOpenEXR"));
    EXPECT_TRUE(test::mapsLibrary(detail::kExrPluginName));
    // ... and the same pixels as the .hdr of the same sky (data_samples/README.md: written from
    // the same float pixels). RGBE shares one exponent per pixel and keeps 8 mantissa bits, the
    // brightest channel's mantissa >= 128: one step is at most max(r, g, b) / 128, which bounds
    // truncation or rounding alike.
    auto hdr = readImage(std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.hdr");
    ASSERT_TRUE(hdr) << hdr.error().message;
    ASSERT_EQ(hdr->rgb.size(), exr->rgb.size());
    constexpr double kRgbeStep = 1.0 / 128;
    for (size_t px = 0; px < exr->rgb.size() / 3; ++px) {
        const float* e = &exr->rgb[px * 3];
        const double tol = kRgbeStep * std::max({e[0], e[1], e[2]});
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(hdr->rgb[px * 3 + c], e[c], tol) << px << " " << c;
    }
}

TEST(PluginMaps, WriteExrLoadsThePluginAndRoundTrips) {
    const std::string dir = scratch("write");
    ExrImage img;
    img.width = 3;
    img.height = 2;
    img.channel_names = {"R", "G", "B"};
    img.data = {{0, 1, 2, 3, 4, 5}, {0.5f, 1.5f, 2.5f, 3.5f, 4.5f, 5.5f}, {-1, -2, -3, -4, -5, -6}};
    // Inconsistent images are refused before any plugin is needed.
    ExrImage bad = img;
    bad.data[1].pop_back();
    Status b = writeExrAtomic(dir + "/bad.exr", bad);
    ASSERT_FALSE(b);
    EXPECT_EQ(b.error().code, ErrorCode::InvalidArgument);
    ASSERT_TRUE(writeExrAtomic(dir + "/t.exr", img));
    EXPECT_TRUE(detail::exrPluginLoaded());
    auto back = readImage(dir + "/t.exr");
    ASSERT_TRUE(back) << back.error().message;
    ASSERT_EQ(back->rgb.size(), 18u);
    for (int px = 0; px < 6; ++px)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(back->rgb[size_t(px) * 3 + c], img.data[c][size_t(px)]) << px << c;
}

// oneTBB is mapped only by the first parallelFor that has more than one thread and item: it
// loads probe_tbb.so, and every item runs exactly once.
TEST(PluginMaps, ParallelForLoadsTbbOnlyWhenParallel) {
    if (detail::tbbPluginLoaded() || test::mapsLibrary("libtbb")) {
        EXPECT_EQ(test::runSelf("PluginMaps.ParallelForLoadsTbbOnlyWhenParallel"), 0);
        return;
    }
    std::vector<int> hits(64, 0);
    auto body = [&](long long i) { ++hits[size_t(i)]; };
    ExecOptions one;
    one.threads = 1;
    parallelFor(one, 64, body);  // one thread
    ExecOptions two;
    two.threads = 2;
    parallelFor(two, 1, body);  // one item
    EXPECT_FALSE(detail::tbbPluginLoaded());
    EXPECT_FALSE(test::mapsLibrary("libtbb"));
    EXPECT_FALSE(test::mapsLibrary(detail::kTbbPluginName));
    EXPECT_EQ(hits[0], 2);
    for (size_t i = 1; i < hits.size(); ++i) ASSERT_EQ(hits[i], 1) << i;
    if (resolvedThreads(ExecOptions{}) < 2) GTEST_SKIP() << "one hardware thread: parallelFor never needs the pool";
    std::vector<std::atomic<int>> counts(1000);
    parallelFor(two, 1000, [&](long long i) { counts[size_t(i)].fetch_add(1); });
    EXPECT_TRUE(detail::tbbPluginLoaded()) << detail::tbbPluginFailure();
    EXPECT_TRUE(test::mapsLibrary("libtbb"));
    EXPECT_TRUE(test::mapsLibrary(detail::kTbbPluginName));
    for (size_t i = 0; i < counts.size(); ++i) ASSERT_EQ(counts[i].load(), 1) << i;
}

// Runs the shproject CLI on `input` with the dynamic loader's file log; returns the log and
// the exit status.
struct LoaderLog {
    int status = -1;
    std::string log;
};
LoaderLog runWithLoaderLog(const std::string& exe, const std::string& input, const std::string& dir) {
    LoaderLog out;
    const std::string prefix = dir + "/ld";
    std::vector<std::string> env_s;
    for (char** e = environ; *e; ++e) {
        const std::string kv(*e);
        if (kv.rfind("LD_DEBUG", 0) != 0 && kv.rfind("OCIO=", 0) != 0) env_s.push_back(kv);
    }
    env_s.push_back("LD_DEBUG=files");
    env_s.push_back("LD_DEBUG_OUTPUT=" + prefix);
    std::vector<char*> envp;
    for (auto& s : env_s) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::string a0 = exe, a1 = input, a2 = "--threads", a3 = "2";
    char* argv[] = {a0.data(), a1.data(), a2.data(), a3.data(), nullptr};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv, envp.data());
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) return out;
    int status = 0;
    if (waitpid(pid, &status, 0) == pid && WIFEXITED(status)) out.status = WEXITSTATUS(status);
    std::ifstream f(prefix + "." + std::to_string(pid));
    std::ostringstream os;
    os << f.rdbuf();
    out.log = os.str();
    return out;
}

TEST(PluginMaps, ShprojectCliLoadsOpenExrAndTbbOnlyWhenNeeded) {
    const std::string exe = std::string(PROBE_BIN_DIR) + "/shproject";
    if (!fs::exists(exe)) GTEST_SKIP() << "shproject not built: " << exe;
    const std::string dir = scratch("cli");
    const LoaderLog hdr = runWithLoaderLog(exe, std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.hdr", dir);
    ASSERT_EQ(hdr.status, 0);
    ASSERT_NE(hdr.log.find("libc.so"), std::string::npos) << "no loader log (LD_DEBUG ignored?)";
    EXPECT_EQ(hdr.log.find("libOpenEXR"), std::string::npos) << hdr.log;
    EXPECT_EQ(hdr.log.find("libOpenColorIO"), std::string::npos) << hdr.log;
    EXPECT_EQ(hdr.log.find("probe_exr.so"), std::string::npos) << hdr.log;
    // A 256x128 .hdr is projected on one thread, whatever --threads says: no oneTBB either.
    EXPECT_EQ(hdr.log.find("libtbb"), std::string::npos) << hdr.log;
    EXPECT_EQ(hdr.log.find("probe_tbb.so"), std::string::npos) << hdr.log;
    const LoaderLog exr = runWithLoaderLog(exe, std::string(PROBE_TEST_DATA_DIR) + "/sky_sun_latlong.exr", dir);
    ASSERT_EQ(exr.status, 0);
    EXPECT_NE(exr.log.find("probe_exr.so"), std::string::npos) << exr.log;
    EXPECT_NE(exr.log.find("libOpenEXR"), std::string::npos) << exr.log;
    EXPECT_EQ(exr.log.find("libOpenColorIO"), std::string::npos) << exr.log;
}

}  // namespace
}  // namespace probe
