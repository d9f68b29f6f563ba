// SPDX-License-Identifier: Apache-2.0
// The glsl and hlsl profiles, compiled as C++: probe_profile_fixtures writes renderShProfile's
// output for profile_fixture::radiance() at build time, and this file #includes the two snippets
// verbatim inside namespaces that map the shading-language types onto GLM's double types. Any
// wrong sign, constant, index or matrix order in the emitted text changes what is compiled here.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <probe/sh.h>

#include "profile_fixture_data.h"

// GLSL: vec3/vec4/mat4 (mat4(...) takes 16 scalars column by column, mat4 * vec4 is M v) are
// exactly GLM's semantics; doubles instead of floats so the check can be tight.
namespace glsl_shim {
using vec3 = glm::dvec3;
using vec4 = glm::dvec4;
using mat4 = glm::dmat4;
using glm::dot;
#include "probe_irradiance.glsl"
}  // namespace glsl_shim

// HLSL: float4x4(...) takes 16 scalars row by row, and mul(M, v) treats v as a column vector.
namespace hlsl_shim {
using float3 = glm::dvec3;
using float4 = glm::dvec4;
struct float4x4 {
    glm::dmat4 m;  // GLM stores columns: m[col][row]
    float4x4(double a00, double a01, double a02, double a03, double a10, double a11, double a12, double a13, double a20,
             double a21, double a22, double a23, double a30, double a31, double a32, double a33)
        : m(glm::transpose(
              glm::dmat4(a00, a01, a02, a03, a10, a11, a12, a13, a20, a21, a22, a23, a30, a31, a32, a33))) {}
};
inline float4 mul(const float4x4& a, const float4& v) { return a.m * v; }
using glm::dot;
#include "probe_irradiance.hlsl"
}  // namespace hlsl_shim

namespace {

// Double evaluation of round-trip-printed constants: only rounding of a 4x4 quadric remains
// (~1e-15 relative); 1e-12 of max|E| catches any real mistake.
constexpr double kRoundTripTol = 1e-12;

struct Reference {
    std::vector<glm::dvec3> n, e;
    double max_e = 0.0;
};

Reference reference() {
    Reference r;
    const probe::IrradianceMatrices m = probe::irradianceMatrices(probe::profile_fixture::radiance());
    r.n = probe::profile_fixture::normals();
    for (const auto& n : r.n) {
        r.e.push_back(probe::evalMatrices(m, n));
        r.max_e = std::max({r.max_e, std::abs(r.e.back().r), std::abs(r.e.back().g), std::abs(r.e.back().b)});
    }
    return r;
}

std::string sci(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    return buf;
}

double maxDiff(const glm::dvec3& a, const glm::dvec3& b) {
    return std::max({std::abs(a.r - b.r), std::abs(a.g - b.g), std::abs(a.b - b.b)});
}

TEST(ShProfileSnippets, GlslEqualsEvalMatrices) {
    const Reference r = reference();
    double worst = 0.0;
    for (size_t k = 0; k < r.n.size(); ++k)
        worst = std::max(worst, maxDiff(glsl_shim::probeIrradiance(r.n[k]), r.e[k]));
    EXPECT_LE(worst, kRoundTripTol * r.max_e);
    RecordProperty("error_over_max_e", sci(worst / r.max_e));
}

TEST(ShProfileSnippets, HlslEqualsEvalMatrices) {
    const Reference r = reference();
    double worst = 0.0;
    for (size_t k = 0; k < r.n.size(); ++k)
        worst = std::max(worst, maxDiff(hlsl_shim::probeIrradiance(r.n[k]), r.e[k]));
    EXPECT_LE(worst, kRoundTripTol * r.max_e);
    RecordProperty("error_over_max_e", sci(worst / r.max_e));
}

// The fixture is not degenerate: E varies over the sphere by much more than the tolerance, so a
// wrong sign on any band would show.
TEST(ShProfileSnippets, FixtureVaries) {
    const Reference r = reference();
    double lo = r.e[0].r, hi = r.e[0].r;
    for (const auto& e : r.e) lo = std::min(lo, e.r), hi = std::max(hi, e.r);
    EXPECT_GT(hi - lo, 0.1 * r.max_e);
}

}  // namespace
