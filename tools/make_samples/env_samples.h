// SPDX-License-Identifier: Apache-2.0
// Analytic environments for data_samples/ and the benchmarks, rasterised as texel AREA AVERAGES
// (so that any exact projection of the image converges to the closed forms in
// data_samples/README.md as the resolution grows, and the gltf lat-long one is exact for L00).
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/parallel.h>

namespace probe::samples {

/// A spherical cap of constant radiance (sun disc, round softbox): every direction d with
/// angle(d, centre) <= half_angle_rad receives `radiance` on top of the sky.
struct Cap {
    glm::dvec3 centre{0.0, 1.0, 0.0};  ///< unit direction toward the light (glTF frame)
    double half_angle_rad = 0.0;
    glm::dvec3 radiance{0.0};
};

/// Radiance L(d) = sky(d.y) + sum of caps, with a sky that depends on the height y = d.y only:
/// y >= 0: horizon + (zenith - horizon) * y (a linear gradient); y < 0: ground (constant).
struct Environment {
    glm::dvec3 horizon{0.0};
    glm::dvec3 zenith{0.0};
    glm::dvec3 ground{0.0};
    std::vector<Cap> caps;

    glm::dvec3 radiance(const glm::dvec3& d) const;
};

/// Sky gradient plus a sun disc (parameters in data_samples/README.md).
Environment skySun();
/// Two round area lights (warm key, cool fill) on a dark uniform background.
Environment studio();
/// Radiance exactly 1 everywhere (white furnace).
Environment furnace();

/// The sun of skySun(): direction toward it and half-angle, for the README and tests.
glm::dvec3 skySunDirection();

/// Supersampling of each texel: a base x base grid of sub-cells, and each sub-cell that a
/// discontinuity (a cap's rim or the horizon) may cross is split 2x2 recursively, up to `depth`
/// times. Each leaf contributes radiance(centre) times its solid angle.
struct Sampling {
    int base = 8;
    int depth = 9;
    /// If > 0, each texel is multiplied by 1 + noise * h, h in [-1, 1) a hash of the texel index
    /// (deterministic): benchmark inputs get photo-like entropy for the EXR/.hdr codecs.
    double noise = 0.0;
};

/// Rasterises `env` into `layout` (gltf lat-long, hcross, vcross, hstrip, vstrip): RGB
/// interleaved, row 0 on top, each texel the solid-angle-weighted average of radiance over the
/// texel; empty cross cells are 0. Every texel's centre direction and solid angle are checked
/// against probe::texelGeometry (the library's mapping is the reference).
/// Errors: ErrorCode::InvalidArgument (unsupported layout or a disagreement with texelGeometry).
Result<std::vector<float>> rasterise(const Environment& env, const EnvLayout& layout, const Sampling& sampling,
                                     const ExecOptions& exec = {});

/// Writes a float RGB EXR (ZIP, attributes probe:layout and probe:latlongConvention) atomically.
Status writeEnvExr(const std::string& path, const EnvLayout& layout, const std::vector<float>& rgb);

/// Writes a Radiance .hdr (RLE RGBE, through OpenImageIO) atomically.
Status writeEnvHdr(const std::string& path, int width, int height, const std::vector<float>& rgb);

}  // namespace probe::samples
