// SPDX-License-Identifier: Apache-2.0
// Spherical harmonics: basis, projection of environment maps, irradiance (Ramamoorthi &
// Hanrahan 2001), the 4x4 irradiance matrices, windowing, rotation.
//
// Basis (docs/conventions.md#spherical-harmonics): real SH without the Condon-Shortley phase, evaluated on world (x, y,
// z) with polar axis +Z (cos theta' = z, phi' = atan2(y, x)), index l(l+1)+m, orthonormal:
//   Y_lm = sqrt(2) K_lm P_l^m(z) cos(m phi')      m > 0
//   Y_l0 = K_l0 P_l^0(z)
//   Y_lm = sqrt(2) K_l|m| P_l^|m|(z) sin(|m| phi')  m < 0
//   K_lm = sqrt((2l+1)/(4 pi) (l-m)!/(l+m)!), P_l^m without (-1)^m.
// For l <= 2 this is three.js's SphericalHarmonics3 basis: 1/(2 sqrt pi), sqrt(3/4pi) y, z, x,
// sqrt(15/4pi) xy, yz, sqrt(5/16pi)(3z^2-1), sqrt(15/4pi) xz, sqrt(15/16pi)(x^2-y^2).
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/parallel.h>

namespace probe {

constexpr int kMaxShOrder = 8;
constexpr int shCoeffCount(int order) { return (order + 1) * (order + 1); }
constexpr int shIndex(int l, int m) { return l * (l + 1) + m; }

/// Real SH coefficients, band-major, shCoeffCount(order) RGB triples in double.
struct ShCoeffs {
    int order = 2;
    std::vector<glm::dvec3> rgb;
    static ShCoeffs zero(int order) {
        return ShCoeffs{order, std::vector<glm::dvec3>(shCoeffCount(order), glm::dvec3(0.0))};
    }
};

/// Y_lm(d) for all l <= order through the general associated-Legendre recurrence.
/// `out` receives shCoeffCount(order) values. d must be unit length. 0 <= order <= kMaxShOrder.
void shBasis(int order, const glm::dvec3& d, double* out);

/// The hard-coded l <= 2 polynomials (the fast path); equal to shBasis(2, ...) to rounding.
void shBasisOrder2(const glm::dvec3& d, double out[9]);

/// Sum_lm c_lm Y_lm(d).
glm::dvec3 evalSh(const ShCoeffs& c, const glm::dvec3& d);

/// Lambertian convolution factor A_l (A0 = pi, A1 = 2pi/3, A2 = pi/4, odd l > 1: 0, even l:
/// 2pi (-1)^(l/2-1) / ((l+2)(l-1)) * l! / (2^l ((l/2)!)^2)).
double irradianceFactor(int l);

/// E_lm = A_l L_lm.
ShCoeffs irradianceFromRadiance(const ShCoeffs& radiance);

// ---------------------------------------------------------------------------------------------
// Windowing (docs/conventions.md#spherical-harmonics)

enum class Window { None, Hann, Lanczos, Sinc4, Auto };
std::string_view windowName(Window w);
std::optional<Window> parseWindow(std::string_view name);

/// h_l for a window with cutoff w (0 for l >= w, except Window::None which is always 1).
/// Window::Auto is not a window shape: pass the resolved Sinc4.
double windowFactor(Window window, int l, double cutoff);

/// The window that was applied: shape and cutoff (cutoff is meaningless for None).
struct WindowChoice {
    Window window = Window::None;
    double cutoff = 0.0;
};

/// Resolves the user's request: the default cutoff is order + 1; Auto bisects (to 1e-3) for the
/// largest sinc4 cutoff in [order+1, 64] that keeps min over the sphere of E_c >= 0 for every
/// channel (exact quadric minimum for order <= 2, a 10242-vertex icosphere above).
WindowChoice resolveWindow(const ShCoeffs& radiance, Window requested, std::optional<double> cutoff);

/// Multiplies band l by h_l.
ShCoeffs applyWindow(const ShCoeffs& c, const WindowChoice& w);

// ---------------------------------------------------------------------------------------------
// Ramamoorthi-Hanrahan matrices

/// One 4x4 matrix per channel with E(n) = n^T M n, n = (x, y, z, 1), built from bands 0..2 of the
/// *radiance* coefficients (c1..c5 computed exactly from A_l and the basis constants).
/// Stored as glm::dmat4, so M[col][row]; the matrices are symmetric.
struct IrradianceMatrices {
    std::array<glm::dmat4, 3> m;
};
IrradianceMatrices irradianceMatrices(const ShCoeffs& radiance);
glm::dvec3 evalMatrices(const IrradianceMatrices& m, const glm::dvec3& n);

/// The exact constants c1..c5 (docs/conventions.md#spherical-harmonics), index 0..4.
std::array<double, 5> rhConstants();

/// Minimum over the unit sphere of the quadric n^T M n (exact: trust-region secular equation on
/// the eigen-decomposition of the 3x3 block).
double quadricMinOnSphere(const glm::dmat4& m);

/// A point of the unit sphere where a function takes an extreme value, and that value.
struct SphereExtremum {
    double value = 0.0;
    glm::dvec3 dir{0.0, 0.0, 1.0};
};

/// quadricMinOnSphere() together with a direction where the minimum is attained (one of them
/// when there are several). The maximum of n^T M n is -quadricMinimumOnSphere(-M).value.
SphereExtremum quadricMinimumOnSphere(const glm::dmat4& m);

/// Minimum over a fixed 10242-vertex icosphere of the channel-wise irradiance sum_lm E_lm Y_lm.
glm::dvec3 shMinOnIcosphere(const ShCoeffs& irradiance);

/// The fixed icosphere of shMinOnIcosphere(): 10242 unit vertices (an icosahedron subdivided
/// five times, neighbouring vertices about 2.2 degrees apart).
const std::vector<glm::dvec3>& icosphereDirections();

// ---------------------------------------------------------------------------------------------
// Rotation

/// Band-l rotation matrix D (row-major (2l+1)^2) with Y_l(R d) = D Y_l(d) for every unit d; R
/// may be any orthogonal matrix (reflections included). Computed by exact quadrature.
std::vector<double> shBandRotation(int l, const glm::dmat3& r);

/// Coefficients of the environment rotated by R: light that arrived from d arrives from R d.
ShCoeffs rotateSh(const ShCoeffs& c, const glm::dmat3& r);

// ---------------------------------------------------------------------------------------------
// Projection

enum class NonfinitePolicy { Error, Zero, Clamp };

struct ProjectOptions {
    int order = 2;
    NonfinitePolicy nonfinite = NonfinitePolicy::Error;
    double clamp_max = 0.0;  ///< > 0: radiance clamped to this (and +Inf under Clamp); 0 = off
    ExecOptions exec;
};

/// Statistics gathered during projection, over texels with solid angle > 0.
struct ProjectionStats {
    double solid_angle = 0.0;
    glm::dvec3 min{0.0}, max{0.0}, mean_radiance{0.0};  ///< mean is solid-angle weighted
    long long nonfinite_pixels = 0;
    long long negative_pixels = 0;
    long long first_nonfinite_x = -1, first_nonfinite_y = -1;
    int first_nonfinite_image = 0;
};

/// Streaming projector: feed rows of the image in any order (each row exactly once), then
/// finish(). Deterministic: rows are reduced in fixed 16-row blocks in row order, so the result
/// is bit-identical for any thread count and any chunking, provided the rows of each 16-row
/// block arrive in order (always so when the chunks come in row order, whatever their size).
///
/// gltf lat-long uses the exact per-cell integral of each Y_lm (separable in the polar frame
/// about +Y, then one exact band rotation to the +Z-polar basis); the other layouts use
/// Y_lm(d_centre) * Omega(texel), whose quadrature error is O(1/N^2) per band.
class ShProjector {
public:
    /// Preconditions: validateLayout(env) ok; 0 <= opt.order <= kMaxShOrder.
    ShProjector(const EnvLayout& env, const ProjectOptions& opt);
    ~ShProjector();
    ShProjector(const ShProjector&) = delete;
    ShProjector& operator=(const ShProjector&) = delete;

    /// Rows [y0, y0 + count) of image `image`, RGB float interleaved (width * count * 3 values).
    /// Non-finite values are handled per opt.nonfinite (under Error they are counted and the
    /// error is returned by finish()).
    void addRows(int image, int y0, int count, const float* rgb);

    /// Worker threads for the following addRows calls (0 = all hardware threads); the result
    /// does not depend on it. A streaming caller lowers it while its decoder thread is the
    /// bottleneck, so that the projection does not take CPU time from the decoder.
    void setThreads(int threads);

    /// The radiance coefficients in the world frame d_world = transform * d_layout.
    /// Errors: ErrorCode::NonFinite (policy Error and non-finite texels were seen).
    Result<ShCoeffs> finish(const glm::dmat3& transform = glm::dmat3(1.0));

    const ProjectionStats& stats() const;

private:
    struct Impl;
    Impl* m_impl;
};

/// Convenience: project a whole in-memory image (all images of the layout concatenated).
Result<ShCoeffs> projectSh(const EnvLayout& env, const float* rgb, const ProjectOptions& opt,
                           const glm::dmat3& transform = glm::dmat3(1.0), ProjectionStats* stats = nullptr);

}  // namespace probe
