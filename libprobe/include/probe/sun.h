// SPDX-License-Identifier: Apache-2.0
// The sun as a light: extraction from an environment map, and the irradiance of a uniform disc
// (docs/sun.md).
//
// Extraction (docs/sun.md#definition): the region is the set of texels connected on the sphere to
// the brightest texel whose luminance is at least `threshold` times the map's mean luminance.
// Inside it the sky under the sun is filled in with a plane fitted to the texels around the
// region; the sun is the excess over that fill, and original = residual + sun exactly, texel by
// texel, in float. There is a sun when the region is compact (every texel within max_radius of
// the sun's direction) and carries at least `min_share` of the map's luminous flux (the share of
// the irradiance averaged over all normals).
//
// Frame: the layout's texel directions (envmap_layout.h) mapped by `transform` (d_world =
// transform * d_layout) into the glTF world frame of docs/conventions.md#world-frame.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>

namespace probe {

/// The defaults and their reasons: docs/sun.md#defaults.
struct SunOptions {
    double threshold = 100.0;     ///< region: luminance >= threshold x the map's mean luminance
    double max_radius_deg = 5.0;  ///< compactness: every region texel within this angle of to_sun
    double min_share = 0.1;       ///< significance: the sun's share of the map's luminous flux
};

/// A sun found in a map. Radiometric quantities are per channel of the working space.
struct Sun {
    glm::dvec3 to_sun{0.0, 1.0, 0.0};  ///< unit, world frame: the direction the light arrives from
    glm::dvec3 illuminance{0.0};       ///< the excess integrated over its solid angle
    double angular_radius = 0.0;       ///< radians: the uniform disc with the excess's second moment
    double solid_angle = 0.0;          ///< 2 pi (1 - cos angular_radius)
    double extent = 0.0;               ///< radians: the largest angle of a region texel from to_sun
    double share = 0.0;                ///< the sun's share of the map's luminous flux
    long long texel_count = 0;         ///< texels in the region

    /// The way the light travels (KHR_lights_punctual's directional light points along it): -to_sun.
    glm::dvec3 direction() const { return -to_sun; }
    /// KHR-style intensity: the largest channel of the illuminance.
    double intensity() const;
    /// KHR-style colour: illuminance / intensity() (zero when the intensity is not positive).
    glm::dvec3 color() const;
    /// The radiance of the uniform disc: illuminance / solid_angle.
    glm::dvec3 discRadiance() const;
};

/// The result of extractSun(). Without a sun, `reason` says why and `residual` is the input.
struct SunExtraction {
    std::optional<Sun> sun;
    std::string reason;           ///< why there is no sun (empty when there is one)
    std::vector<float> residual;  ///< the map without the sun, same layout as the input
    /// The sun's texels: flat texel index (image * W * H + row * W + column) and RGB excess;
    /// residual + excess equals the input exactly at these texels, and residual is the input
    /// elsewhere.
    std::vector<long long> texels;
    std::vector<float> excess;  ///< 3 floats per entry of `texels`
};

/// Finds and separates the sun of a map (all images of the layout concatenated, RGB interleaved).
/// Non-finite texels are never part of the sun or of the map's mean; they are left as they are in
/// the residual (the caller's non-finite policy then applies to it).
/// Errors: InvalidArgument (layout invalid, threshold not > 0, max_radius_deg outside (0, 45],
/// min_share outside [0, 1]).
Result<SunExtraction> extractSun(const EnvLayout& env, const float* rgb, const glm::dmat3& transform,
                                 const SunOptions& opt = {});

/// The integral over a cap of unit radiance and half-angle alpha (0 < alpha < pi/2) of
/// max(0, cos(angle to the normal)), for a cap whose axis makes angle beta (0..pi) with the normal:
/// the exact closed form (docs/sun.md#irradiance-of-the-disc), correct on both sides of and across
/// the terminator.
double capCosineIntegral(double alpha, double beta);

/// The sun's irradiance at a surface of unit normal n: discRadiance() x capCosineIntegral.
glm::dvec3 sunIrradiance(const Sun& sun, const glm::dvec3& n);

}  // namespace probe
