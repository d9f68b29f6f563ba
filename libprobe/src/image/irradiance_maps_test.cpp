// SPDX-License-Identifier: Apache-2.0
// The hierarchical exact irradiance (exactIrradiance) on the real maps of /work/shared/data against
// the full sum in double over the same samples (docs/irradiance.md#exact-method). Skipped when
// the shared data is absent; the DDS cube maps also need the probe_oiio plugin.
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <probe/env_input.h>
#include <probe/irradiance.h>

#include "irradiance_oracle.h"

namespace probe {
namespace {

namespace fs = std::filesystem;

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
    std::vector<glm::dvec3> faces;  // neighbours walked as groups, across the face seams
    std::vector<double> unused;
    layoutDirections(EnvLayout{Layout::Faces, LatLongConvention::Gltf, 6, 6}, faces, unused);
    normals.insert(normals.end(), faces.begin(), faces.end());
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
        EXPECT_LT(test::worstTreeError(*s, normals), 1e-9) << m;
        ++tested;
    }
    if (tested == 0) GTEST_SKIP() << "none of the maps found under " << root;
}

}  // namespace
}  // namespace probe
