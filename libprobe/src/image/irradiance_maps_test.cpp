// SPDX-License-Identifier: Apache-2.0
// The hierarchical exact irradiance (exactIrradiance) on the real maps of /work/shared/data against
// the full sum in double over the same samples (docs/irradiance.md#exact-method). Skipped when
// the shared data is absent; the DDS cube maps also need the probe_oiio plugin.
#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <probe/env_input.h>
#include <probe/irradiance.h>

namespace probe {
namespace {

namespace fs = std::filesystem;

// Worst |E_tree - E_full| / sum |w| max(0, n.a) over the normals, per channel.
double worstAgainstFullSum(const CosineSamples& s, const std::vector<glm::dvec3>& normals) {
    const std::vector<glm::dvec3> e = exactIrradiance(s, normals);
    double worst = 0.0;
    for (size_t k = 0; k < normals.size(); ++k) {
        const glm::dvec3& n = normals[k];
        long double acc[3] = {0, 0, 0}, mag[3] = {0, 0, 0};
        for (size_t i = 0; i < s.size(); ++i) {
            const double d = n.x * double(s.ax[i]) + n.y * double(s.ay[i]) + n.z * double(s.az[i]);
            if (!(d > 0.0)) continue;
            const double w[3] = {s.wr[i], s.wg[i], s.wb[i]};
            for (int c = 0; c < 3; ++c) {
                acc[c] += (long double)(d * w[c]);
                mag[c] += (long double)(d * std::abs(w[c]));
            }
        }
        for (int c = 0; c < 3; ++c) {
            const double diff = std::abs(e[k][c] - double(acc[c]));
            worst = std::max(worst, mag[c] > 0 ? diff / double(mag[c]) : (diff > 0.0 ? INFINITY : 0.0));
        }
    }
    return worst;
}

TEST(IrradianceRealMaps, TreeEqualsFullSumWithin1e9) {
    const std::string root = std::string(PROBE_SHARED_DATA_DIR) + "/envmaps/";
    if (!fs::exists(root)) GTEST_SKIP() << "shared data absent: " << root;
    const char* maps[] = {"debevec-grace-latlong-pbrtv2/grace_latlong.exr",
                          "polyhaven-bevy/spiaggia_di_mondello_1k.hdr", "usc-ict-lowres-probulator/ennis.hdr",
                          "usc-ict-lowres-probulator/uffizi.hdr", "debevec-cross-bc6h-starsx/stpeters_cross.dds"};
    std::mt19937 rng(21);
    std::normal_distribution<double> g;
    std::vector<glm::dvec3> normals;
    for (int k = 0; k < 120; ++k) normals.push_back(glm::normalize(glm::dvec3(g(rng), g(rng), g(rng))));
    normals.push_back({0.0, 1.0, 0.0});
    normals.push_back({0.0, -1.0, 0.0});
    int tested = 0;
    for (const char* m : maps) {
        if (!fs::exists(root + m)) continue;
        EnvInputOptions opt;
        opt.paths = {root + m};
        Result<EnvImage> img = readEnvironmentFile(opt);
        if (!img && std::string(m).ends_with(".dds")) continue;  // probe_oiio not built
        ASSERT_TRUE(img) << m << ": " << img.error().message;
        Result<CosineSamples> s = cosineSamples(img->layout, img->rgb.data());
        ASSERT_TRUE(s) << m;
        EXPECT_LT(worstAgainstFullSum(*s, normals), 1e-9) << m;
        ++tested;
    }
    if (tested == 0) GTEST_SKIP() << "none of the maps found under " << root;
}

}  // namespace
}  // namespace probe
