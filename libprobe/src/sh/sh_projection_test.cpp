// SPDX-License-Identifier: Apache-2.0
#include <probe/sh.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/quadrature_impl.h"
#include "sh/sh_row_kernel.h"

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;
// Lat-long projection (both conventions) is an exact integral: only rounding remains.
constexpr double kExactTol = 1e-12;

EnvLayout make(Layout l, int w, int h, LatLongConvention c = LatLongConvention::Gltf) {
    EnvLayout e;
    e.layout = l;
    e.width = w;
    e.height = h;
    e.convention = c;
    return e;
}

// Fills every texel with f(texel centre direction) (for all images of the layout).
std::vector<float> render(const EnvLayout& env, const std::function<glm::dvec3(const glm::dvec3&)>& f) {
    std::vector<float> img(size_t(imageCount(env)) * env.width * env.height * 3, 0.0f);
    size_t k = 0;
    for (int im = 0; im < imageCount(env); ++im)
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i, k += 3) {
                const TexelGeometry g = texelGeometry(env, im, i, j);
                const glm::dvec3 v = f(g.dir);
                img[k] = float(v.x), img[k + 1] = float(v.y), img[k + 2] = float(v.z);
            }
    return img;
}

ShCoeffs project(const EnvLayout& env, const std::vector<float>& img, int order, int threads = 2,
                 const glm::dmat3& t = glm::dmat3(1.0)) {
    ProjectOptions opt;
    opt.order = order;
    opt.exec.threads = threads;
    auto r = projectSh(env, img.data(), opt, t);
    EXPECT_TRUE(r.ok());
    return r.ok() ? *r : ShCoeffs::zero(order);
}

TEST(ShProjection, WhiteFurnaceLatLongIsExactAtEverySize) {
    for (int h : {1, 2, 3, 7, 32, 100, 512})
        for (LatLongConvention conv : {LatLongConvention::Gltf, LatLongConvention::OpenExr}) {
            const EnvLayout env = make(Layout::LatLong, 2 * h, h, conv);
            const auto img = render(env, [](const glm::dvec3&) { return glm::dvec3(1.0); });
            const ShCoeffs L = project(env, img, 4);
            EXPECT_NEAR(L.rgb[0].x / (2.0 * std::sqrt(kPi)), 1.0, kExactTol) << h;
            for (size_t i = 1; i < L.rgb.size(); ++i) EXPECT_LE(std::abs(L.rgb[i].y), kExactTol) << h << " coeff " << i;
            const ShCoeffs E = irradianceFromRadiance(L);
            EXPECT_NEAR(E.rgb[0].z / (2.0 * kPi * std::sqrt(kPi)), 1.0, kExactTol);
            const IrradianceMatrices m = irradianceMatrices(L);
            for (glm::dvec3 n : {glm::dvec3(1, 0, 0), glm::dvec3(0, 1, 0), glm::normalize(glm::dvec3(1, -2, 3))})
                EXPECT_NEAR(evalMatrices(m, n).x / kPi, 1.0, kExactTol);
        }
}

// The exact lat-long projection of a piecewise-constant map (random texel values) against an
// independent oracle: each texel's cell integrated directly in the world frame, the real SH
// basis Y_lm(d) times L over the cell by a composite 10 x 10 Gauss-Legendre product rule in
// (polar angle, azimuth), with the cell bounds written out from each convention's definition (gltf: cells of
// pi/h x 2pi/w; openexr, Imf::LatLongMap: centres on the poles and the seam, half cells there)
// and its direction formula checked against texelGeometry() at the centre. No separation, no
// band rotation, no row loop: a wrong azimuth origin, direction or edge cell fails here.
TEST(ShProjection, LatLongCellIntegralsMatchADirectOracle) {
    const auto& gl = gaussLegendre(10);
    struct Case {
        LatLongConvention conv;
        int w, h;
    };
    std::mt19937 rng(17);
    std::uniform_real_distribution<float> u(0.0f, 2.0f);
    for (Case c : {Case{LatLongConvention::Gltf, 14, 7}, Case{LatLongConvention::Gltf, 2, 1},
                   Case{LatLongConvention::OpenExr, 14, 7}, Case{LatLongConvention::OpenExr, 18, 9},
                   Case{LatLongConvention::OpenExr, 2, 1}, Case{LatLongConvention::OpenExr, 6, 3},
                   Case{LatLongConvention::OpenExr, 4, 2}})
        for (int order : {2, 5}) {
            const EnvLayout env = make(Layout::LatLong, c.w, c.h, c.conv);
            const bool exr = c.conv == LatLongConvention::OpenExr;
            std::vector<float> img(size_t(c.w) * c.h * 3);
            for (float& v : img) v = u(rng);
            const int n = shCoeffCount(order);
            std::vector<glm::dvec3> want(n, glm::dvec3(0.0));
            double y[shCoeffCount(kMaxShOrder)];
            for (int j = 0; j < c.h; ++j)
                for (int i = 0; i < c.w; ++i) {
                    // The cell as (polar angle from +Y) x (an azimuth a) and the direction of (t, a).
                    double t0, t1, a0, a1;
                    std::function<glm::dvec3(double, double)> dir;
                    if (!exr) {
                        t0 = kPi * j / c.h, t1 = kPi * (j + 1) / c.h;
                        a0 = 2 * kPi * (double(i) / c.w - 0.5), a1 = 2 * kPi * (double(i + 1) / c.w - 0.5);
                        dir = [](double t, double p) {
                            return glm::dvec3(std::sin(t) * std::cos(p), std::cos(t), std::sin(t) * std::sin(p));
                        };
                    } else {
                        // latitude pi/2 - t; longitude lon = a: pi at column 0, -pi at column w-1.
                        const double tc = c.h > 1 ? kPi * j / (c.h - 1.0) : 0.5 * kPi;
                        const double th = c.h > 1 ? 0.5 * kPi / (c.h - 1.0) : 0.5 * kPi;
                        t0 = std::max(0.0, tc - th), t1 = std::min(kPi, tc + th);
                        const double lc = c.w > 1 ? kPi - 2 * kPi * i / (c.w - 1.0) : 0.0;
                        const double lh = c.w > 1 ? kPi / (c.w - 1.0) : kPi;
                        a0 = std::max(-kPi, lc - lh), a1 = std::min(kPi, lc + lh);
                        dir = [](double t, double lon) {
                            const double lat = 0.5 * kPi - t;
                            return glm::dvec3(std::sin(lon) * std::cos(lat), std::sin(lat),
                                              std::cos(lon) * std::cos(lat));
                        };
                    }
                    if (c.w > 1 && c.h > 1) {  // the oracle's cell centre is the layout's texel direction
                        const double ac = exr ? kPi - 2 * kPi * i / (c.w - 1.0) : 0.5 * (a0 + a1);
                        const double tc = exr ? kPi * j / (c.h - 1.0) : 0.5 * (t0 + t1);
                        const glm::dvec3 d = dir(tc, ac), g = texelGeometry(env, 0, i, j).dir;
                        ASSERT_NEAR(glm::length(d - g), 0.0, 1e-12) << i << "," << j;
                    }
                    const glm::dvec3 L(img[(size_t(j) * c.w + i) * 3], img[(size_t(j) * c.w + i) * 3 + 1],
                                       img[(size_t(j) * c.w + i) * 3 + 2]);
                    // Composite: pieces of at most pi/16 each way (the rule is exact for polynomials,
                    // and on such pieces the trigonometric integrand is one to rounding).
                    const int pt = int(std::ceil((t1 - t0) / (kPi / 16))), pa = int(std::ceil((a1 - a0) / (kPi / 16)));
                    for (int ti = 0; ti < pt; ++ti)
                        for (int ai = 0; ai < pa; ++ai) {
                            const double b0 = t0 + (t1 - t0) * ti / pt, b1 = t0 + (t1 - t0) * (ti + 1) / pt;
                            const double c0 = a0 + (a1 - a0) * ai / pa, c1 = a0 + (a1 - a0) * (ai + 1) / pa;
                            for (size_t p = 0; p < gl.x.size(); ++p)
                                for (size_t q = 0; q < gl.x.size(); ++q) {
                                    const double t = 0.5 * (b0 + b1) + 0.5 * (b1 - b0) * gl.x[p];
                                    const double a = 0.5 * (c0 + c1) + 0.5 * (c1 - c0) * gl.x[q];
                                    const double wgt = 0.25 * (b1 - b0) * (c1 - c0) * gl.w[p] * gl.w[q] * std::sin(t);
                                    shBasis(order, dir(t, a), y);
                                    for (int k = 0; k < n; ++k) want[k] += wgt * y[k] * L;
                                }
                        }
                }
            const ShCoeffs got = project(env, img, order, 1);
            double scale = 0;
            for (const auto& v : want) scale = std::max(scale, std::abs(v.x));
            for (int k = 0; k < n; ++k)
                for (int ch = 0; ch < 3; ++ch)
                    EXPECT_NEAR(got.rgb[k][ch], want[k][ch], kExactTol * scale)
                        << (exr ? "openexr " : "gltf ") << c.w << "x" << c.h << " order " << order << " coeff " << k;
        }
}

TEST(ShProjection, WhiteFurnaceCubeLayoutsBands1To3VanishBySymmetry) {
    // Cube texel sets are symmetric under the octahedral group: bands 1..3 cancel exactly.
    // Band 4 leaks at O(1/N^2) (midpoint rule); the measured values are in docs/sh.md.
    auto band4 = [](const EnvLayout& env) {
        const auto img = render(env, [](const glm::dvec3&) { return glm::dvec3(1.0); });
        const ShCoeffs L = project(env, img, 4);
        EXPECT_NEAR(L.rgb[0].x / (2 * std::sqrt(kPi)), 1.0, kExactTol) << layoutName(env.layout);
        for (int i = 1; i < 16; ++i) EXPECT_LE(std::abs(L.rgb[i].x), kExactTol) << layoutName(env.layout) << " " << i;
        double b4 = 0;
        for (int i = 16; i < 25; ++i) b4 = std::max(b4, std::abs(L.rgb[i].x));
        return b4 / L.rgb[0].x;
    };
    for (Layout l : {Layout::HCross, Layout::VCross, Layout::HStrip, Layout::VStrip, Layout::Faces, Layout::Cube3x2,
                     Layout::ExrCube}) {
        auto sized = [&](int n) {
            switch (l) {
                case Layout::HCross:
                    return make(l, 4 * n, 3 * n);
                case Layout::VCross:
                    return make(l, 3 * n, 4 * n);
                case Layout::HStrip:
                    return make(l, 6 * n, n);
                case Layout::VStrip:
                case Layout::ExrCube:
                    return make(l, n, 6 * n);
                case Layout::Cube3x2:
                    return make(l, 3 * n, 2 * n);
                default:
                    return make(l, n, n);
            }
        };
        const double leak32 = band4(sized(32)), leak64 = band4(sized(64));
        // Measured at 32: 4.6e-4 (GL faces); second order: halving the texel divides it by ~4.
        EXPECT_LT(leak32, 1e-3) << layoutName(l);
        EXPECT_GT(leak32 / leak64, 3.5) << layoutName(l);
        EXPECT_LT(leak32 / leak64, 4.5) << layoutName(l);
    }
}

TEST(ShProjection, WhiteFurnaceOtherLayoutsLeakAtSecondOrder) {
    // Midpoint-rule leakage into l >= 1 shrinks like 1/N^2: doubling N divides it by ~4.
    struct Case {
        Layout layout;
        LatLongConvention conv;
        int n;  // height (lat-long) or size
    };
    for (Case c : {Case{Layout::Angular, LatLongConvention::Gltf, 128},
                   Case{Layout::MirrorBall, LatLongConvention::Gltf, 128}}) {
        double leak[2];
        for (int k = 0; k < 2; ++k) {
            const int n = c.n << k;
            const EnvLayout env = c.layout == Layout::LatLong ? make(c.layout, 2 * n, n, c.conv) : make(c.layout, n, n);
            const auto img = render(env, [](const glm::dvec3&) { return glm::dvec3(1.0); });
            const ShCoeffs L = project(env, img, 2);
            EXPECT_NEAR(L.rgb[0].x / (2 * std::sqrt(kPi)), 1.0, 1e-12) << layoutName(c.layout);
            leak[k] = 0;
            for (int i = 1; i < 9; ++i) leak[k] = std::max(leak[k], std::abs(L.rgb[i].x) / L.rgb[0].x);
        }
        EXPECT_LT(leak[0], 5e-3) << layoutName(c.layout);
        // Second order: the ratio is ~4 (allow 2.5 for rounding at the finer size).
        EXPECT_TRUE(leak[1] < 1e-9 || leak[0] / leak[1] > 2.5)
            << layoutName(c.layout) << " " << leak[0] << " " << leak[1];
    }
}

TEST(ShProjection, OrthonormalityOverEachLayout) {
    // Project Y_j (sampled at texel centres) and compare with delta_ij.
    constexpr double kOrthoTol = 1e-3;
    for (const EnvLayout& env :
         {make(Layout::LatLong, 128, 64), make(Layout::LatLong, 128, 64, LatLongConvention::OpenExr),
          make(Layout::Faces, 32, 32), make(Layout::HCross, 128, 96), make(Layout::ExrCube, 32, 192),
          make(Layout::Angular, 128, 128), make(Layout::MirrorBall, 256, 256)}) {
        for (int j = 0; j < 9; ++j) {
            const auto img = render(env, [&](const glm::dvec3& d) {
                double y[9];
                shBasisOrder2(d, y);
                return glm::dvec3(y[j]);
            });
            const ShCoeffs L = project(env, img, 2);
            for (int i = 0; i < 9; ++i)
                EXPECT_NEAR(L.rgb[i].x, i == j ? 1.0 : 0.0, kOrthoTol)
                    << layoutName(env.layout) << " " << i << "," << j;
        }
    }
}

// Zonal coefficients of a uniform cap of half-angle alpha about +axis, radiance 1:
// L_l0 = 2 pi K_l0 ∫_{cos a}^1 P_l(t) dt; rotated to axis a: L_lm = sqrt(4pi/(2l+1)) L_l0 Y_lm(a).
ShCoeffs capCoefficients(int order, double alpha, const glm::dvec3& axis) {
    ShCoeffs c = ShCoeffs::zero(order);
    double y[shCoeffCount(kMaxShOrder)];
    shBasis(order, axis, y);
    const double t = std::cos(alpha);
    for (int l = 0; l <= order; ++l) {
        const double integral =
            l == 0 ? 1.0 - t : (std::legendre(l - 1, t) - std::legendre(l + 1, t)) / (2.0 * l + 1.0);
        const double zl = 2.0 * kPi * std::sqrt((2.0 * l + 1.0) / (4.0 * kPi)) * integral;
        for (int m = -l; m <= l; ++m)
            c.rgb[shIndex(l, m)] = glm::dvec3(std::sqrt(4.0 * kPi / (2.0 * l + 1.0)) * zl * y[shIndex(l, m)]);
    }
    return c;
}

TEST(ShProjection, CapAlignedWithRowsIsExact) {
    // A cap around +Y whose rim is a row boundary is piecewise constant on the cells: exact.
    const int h = 180, rows = 7;  // alpha = 7 degrees
    const EnvLayout env = make(Layout::LatLong, 2 * h, h);
    std::vector<float> img(size_t(2 * h) * h * 3, 0.0f);
    std::fill(img.begin(), img.begin() + size_t(rows) * 2 * h * 3, 1.0f);
    const ShCoeffs L = project(env, img, 6);
    const ShCoeffs ref = capCoefficients(6, kPi * rows / h, {0, 1, 0});
    for (size_t i = 0; i < L.rgb.size(); ++i) EXPECT_NEAR(L.rgb[i].x, ref.rgb[i].x, kExactTol) << i;
}

TEST(ShProjection, SmallBrightCapAnyDirection) {
    // A 3-degree cap of radiance 1000 in an arbitrary direction, rendered by texel-centre
    // membership at 2048x1024. The error comes only from rim texels: ~perimeter x texel / area.
    const double alpha = 3.0 * kPi / 180.0;
    const glm::dvec3 axis = glm::normalize(glm::dvec3(0.4, 0.5, -0.7));
    const EnvLayout env = make(Layout::LatLong, 2048, 1024);
    const auto img = render(
        env, [&](const glm::dvec3& d) { return glm::dvec3(glm::dot(d, axis) >= std::cos(alpha) ? 1000.0 : 0.0); });
    const ShCoeffs L = project(env, img, 2);
    const ShCoeffs ref = capCoefficients(2, alpha, axis);
    // Rim error estimate: 2 pi alpha * (pi/1024) / (pi alpha^2) ~ 4% ... averaged over the rim
    // it cancels to well under 1%.
    constexpr double kCapRelTol = 1e-2;
    for (int i = 0; i < 9; ++i)
        EXPECT_NEAR(L.rgb[i].x / 1000.0, ref.rgb[i].x, kCapRelTol * std::abs(ref.rgb[0].x)) << i;
}

TEST(ShProjection, SameEnvironmentInEveryLayout) {
    // A smooth environment (sky gradient + broad lobe) sampled at texel centres of each layout.
    // Tolerance: the midpoint rule's O(h^2) error for h = 2/64 on a cube face, with a margin.
    constexpr double kLayoutTol = 2e-3;
    const glm::dvec3 lobe = glm::normalize(glm::dvec3(0.6, 0.3, -0.5));
    auto f = [&](const glm::dvec3& d) {
        const double s = std::exp(4.0 * (glm::dot(d, lobe) - 1.0));
        return glm::dvec3(0.5 + 0.4 * d.y + 2.0 * s, 0.3 + 0.1 * d.x + s, 0.2 + 0.2 * d.z * d.z);
    };
    const EnvLayout ref_env = make(Layout::LatLong, 1024, 512);
    const ShCoeffs ref = project(ref_env, render(ref_env, f), 2);
    for (const EnvLayout& env :
         {make(Layout::LatLong, 256, 128, LatLongConvention::OpenExr), make(Layout::HCross, 256, 192),
          make(Layout::VCross, 192, 256), make(Layout::HStrip, 384, 64), make(Layout::VStrip, 64, 384),
          make(Layout::Faces, 64, 64), make(Layout::ExrCube, 64, 384), make(Layout::Angular, 256, 256),
          make(Layout::MirrorBall, 512, 512)}) {
        const ShCoeffs L = project(env, render(env, f), 2);
        for (int i = 0; i < 9; ++i)
            for (int ch = 0; ch < 3; ++ch)
                EXPECT_NEAR(L.rgb[i][ch], ref.rgb[i][ch], kLayoutTol * ref.rgb[0][ch])
                    << layoutName(env.layout) << " " << i;
    }
}

TEST(ShProjection, TransformRotatesTheEnvironment) {
    // Projecting with T equals rotating the unrotated projection by T.
    std::mt19937 rng(9);
    const EnvLayout env = make(Layout::LatLong, 64, 32);
    const auto img = render(env, [](const glm::dvec3& d) { return glm::dvec3(1 + d.x, 1 + d.y * d.z, 2 + d.z); });
    FrameOptions fr;
    fr.up_z = true;
    fr.rotate_y_deg = 33;
    fr.flip_x = true;
    const glm::dmat3 t = frameTransform(fr);
    const ShCoeffs a = project(env, img, 3, 2, t);
    const ShCoeffs b = rotateSh(project(env, img, 3), t);
    for (size_t i = 0; i < a.rgb.size(); ++i) EXPECT_NEAR(a.rgb[i].x, b.rgb[i].x, 1e-12);
    // --rotate-y 90 moves the image centre (+X) to -Z: a lobe at +X shows up in L1,0 (z) < 0.
    const auto lobe = render(env, [](const glm::dvec3& d) { return glm::dvec3(std::max(0.0, d.x)); });
    FrameOptions r90;
    r90.rotate_y_deg = 90;
    const ShCoeffs c = project(env, lobe, 1, 2, frameTransform(r90));
    EXPECT_LT(c.rgb[2].x, -0.5);
    EXPECT_NEAR(c.rgb[3].x, 0.0, 1e-12);
}

TEST(ShProjection, DeterministicForAnyThreadCount) {
    const EnvLayout env = make(Layout::LatLong, 300, 150);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0.0f, 100.0f);
    std::vector<float> img(size_t(300) * 150 * 3);
    for (float& v : img) v = u(rng);
    const ShCoeffs a = project(env, img, 4, 1), b = project(env, img, 4, 2), c = project(env, img, 4, 8);
    ASSERT_EQ(std::memcmp(a.rgb.data(), b.rgb.data(), a.rgb.size() * sizeof(glm::dvec3)), 0);
    ASSERT_EQ(std::memcmp(a.rgb.data(), c.rgb.data(), a.rgb.size() * sizeof(glm::dvec3)), 0);
    // Chunking does not matter either.
    ProjectOptions opt;
    opt.order = 4;
    ShProjector p(env, opt);
    for (int y = 0; y < 150; y += 7) p.addRows(0, y, std::min(7, 150 - y), img.data() + size_t(y) * 300 * 3);
    const ShCoeffs d = *p.finish();
    ASSERT_EQ(std::memcmp(a.rgb.data(), d.rgb.data(), a.rgb.size() * sizeof(glm::dvec3)), 0);
}

TEST(ShProjection, NonFinitePolicies) {
    const EnvLayout env = make(Layout::LatLong, 8, 4);
    std::vector<float> img(8 * 4 * 3, 1.0f);
    img[(2 * 8 + 5) * 3 + 1] = std::numeric_limits<float>::quiet_NaN();
    img[(3 * 8 + 1) * 3] = std::numeric_limits<float>::infinity();
    ProjectOptions opt;
    ProjectionStats st;
    auto r = projectSh(env, img.data(), opt, glm::dmat3(1.0), &st);
    ASSERT_FALSE(r.ok());
    EXPECT_EQ(r.error().code, ErrorCode::NonFinite);
    EXPECT_NE(r.error().message.find("2 pixel(s)"), std::string::npos);
    EXPECT_NE(r.error().message.find("(5, 2)"), std::string::npos);
    opt.nonfinite = NonfinitePolicy::Zero;
    ASSERT_TRUE(projectSh(env, img.data(), opt, glm::dmat3(1.0), &st).ok());
    EXPECT_EQ(st.nonfinite_pixels, 2);
    EXPECT_EQ(st.max.x, 1.0);
    opt.nonfinite = NonfinitePolicy::Clamp;
    opt.clamp_max = 50.0;
    ASSERT_TRUE(projectSh(env, img.data(), opt, glm::dmat3(1.0), &st).ok());
    EXPECT_EQ(st.max.x, 50.0);
    EXPECT_NEAR(st.solid_angle, 4 * kPi, 1e-12);
}

// --- the exact lat-long row loop (sh_row_kernel.cpp) -----------------------------------------

constexpr detail::RowKernelIsa kRowKernelIsas[] = {detail::RowKernelIsa::Avx2, detail::RowKernelIsa::Avx512};

// A row of w pixels: values in [-0.2, 4), with NaN, +-Inf and and 1e30 sprinkled in.
std::vector<float> kernelRow(int w, unsigned seed, bool specials) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(-0.2f, 4.0f);
    std::vector<float> row(size_t(w) * 3);
    for (float& v : row) v = u(rng);
    if (specials)
        for (int i = 0; i < w; i += 7) {
            const float s[4] = {NAN, INFINITY, -INFINITY, 1e30f};
            row[size_t(3 * i + (i % 3))] = s[(i / 7) % 4];
        }
    return row;
}

// Column tables of a lat-long row as sh_projection.cpp builds them: [dphi, t_1..t_K].
std::vector<double> kernelTables(int w, int order) {
    const int s = 2 * order + 1;
    std::vector<double> t(size_t(w) * s);
    for (int i = 0; i < w; ++i) {
        const double p0 = 2 * kPi * (double(i) / w - 0.5), p1 = 2 * kPi * (double(i + 1) / w - 0.5);
        t[size_t(i) * s] = p1 - p0;
        for (int m = 1; m <= order; ++m) {
            t[size_t(i) * s + 2 * m - 1] = (std::sin(m * p1) - std::sin(m * p0)) / m;
            t[size_t(i) * s + 2 * m] = (std::cos(m * p0) - std::cos(m * p1)) / m;
        }
    }
    return t;
}

// The row loop against a plain column-order double loop (the oracle), for every order, widths
// that leave every tail length, with and without specials, under each policy; and its builds
// (baseline, AVX2, AVX-512VL: those this CPU has) against each other, which must agree bit for bit.
TEST(ShRowKernel, MatchesPlainLoopAndBuildsAgreeBitForBit) {
    // The kernel sums in 4 lanes, the oracle in one: they differ by rounding only. |terms| <= 4 x
    // 2 pi / w and w <= 1029 terms, so 1e-13 of the absolute-sum scale is well above rounding.
    constexpr double kSumTol = 1e-13;
    const detail::RowPolicy policies[] = {{NonfinitePolicy::Zero, 0.0},
                                          {NonfinitePolicy::Clamp, 0.0},
                                          {NonfinitePolicy::Clamp, 3.5},
                                          {NonfinitePolicy::Error, 2.0}};
    for (int order = 0; order <= kMaxShOrder; ++order)
        for (int w : {1, 2, 3, 4, 5, 6, 7, 8, 13, 64, 1029}) {
            const int k = 2 * order;
            const std::vector<double> tab = kernelTables(w, order);
            detail::RowTables tables(w, k);
            for (int i = 0; i < w; ++i)
                for (int q = 1; q <= k; ++q) tables.at(i, q) = tab[size_t(i) * (k + 1) + q];
            for (bool specials : {false, true})
                for (const detail::RowPolicy& pol : policies) {
                    const std::vector<float> row = kernelRow(w, unsigned(w * 31 + order), specials);
                    // oracle
                    double s[2 * kMaxShOrder + 1][3] = {}, abs_s[2 * kMaxShOrder + 1][3] = {};
                    float mn[3] = {INFINITY, INFINITY, INFINITY}, mx[3] = {-INFINITY, -INFINITY, -INFINITY};
                    long long neg = 0, nonfinite = 0;
                    int first = -1;
                    for (int i = 0; i < w; ++i) {
                        bool nf = false;
                        float v[3];
                        for (int c = 0; c < 3; ++c) v[c] = detail::sanitizeRadiance(row[3 * i + c], pol, nf);
                        if (nf && first < 0) first = i;
                        nonfinite += nf;
                        neg += (v[0] < 0) || (v[1] < 0) || (v[2] < 0);
                        for (int c = 0; c < 3; ++c) {
                            mn[c] = std::min(mn[c], v[c]);
                            mx[c] = std::max(mx[c], v[c]);
                            s[0][c] += v[c];
                            abs_s[0][c] += std::abs(v[c]);
                            for (int q = 1; q <= k; ++q) {
                                s[q][c] += double(v[c]) * tab[size_t(i) * (k + 1) + q];
                                abs_s[q][c] += std::abs(double(v[c]) * tab[size_t(i) * (k + 1) + q]);
                            }
                        }
                    }
                    SCOPED_TRACE("order " + std::to_string(order) + " w " + std::to_string(w) + " specials " +
                                 std::to_string(specials) + " clamp " + std::to_string(pol.clamp_max));
                    detail::RowSums base;
                    detail::limitRowKernel(detail::RowKernelIsa::Baseline);
                    detail::latlongRowSums(row.data(), tables, pol, base);
                    for (int q = 0; q <= k; ++q)
                        for (int c = 0; c < 3; ++c)
                            EXPECT_NEAR(base.s[q][c], s[q][c], kSumTol * std::max(1.0, abs_s[q][c]));
                    for (auto isa : kRowKernelIsas) {
                        detail::limitRowKernel(isa);
                        if (detail::activeRowKernel() != isa) continue;  // this CPU does not have it
                        SCOPED_TRACE("build " + std::to_string(int(isa)));
                        detail::RowSums fast;
                        detail::latlongRowSums(row.data(), tables, pol, fast);
                        for (int q = 0; q <= k; ++q)
                            for (int c = 0; c < 3; ++c)
                                EXPECT_EQ(std::memcmp(&base.s[q][c], &fast.s[q][c], sizeof(double)), 0)
                                    << q << " " << c;
                        for (int c = 0; c < 3; ++c) {
                            EXPECT_EQ(fast.min[c], mn[c]);
                            EXPECT_EQ(fast.max[c], mx[c]);
                        }
                        EXPECT_EQ(fast.negative, neg);
                        EXPECT_EQ(fast.nonfinite, nonfinite);
                        EXPECT_EQ(fast.first_nonfinite_x, first);
                    }
                }
        }
    detail::limitRowKernel(detail::RowKernelIsa::Avx512);
    if (detail::activeRowKernel() != detail::RowKernelIsa::Avx512)
        std::printf("note: this CPU lacks AVX-512VL%s; only the builds it has were checked\n",
                    detail::activeRowKernel() == detail::RowKernelIsa::Baseline ? " and AVX2" : "");
}

// Whole projections are bit-identical whichever build of the row loop runs.
TEST(ShRowKernel, ProjectionIdenticalForEveryBuild) {
    const EnvLayout env = make(Layout::LatLong, 206, 103);  // 2:1, with a 2-column tail
    std::vector<float> img =
        render(env, [](const glm::dvec3& d) { return glm::dvec3(1.0 + d.x, 2.0 + d.y * d.z, std::exp(3.0 * d.z)); });
    for (int order : {2, 5}) {
        ProjectOptions opt;
        opt.order = order;
        detail::limitRowKernel(detail::RowKernelIsa::Baseline);
        auto a = projectSh(env, img.data(), opt);
        ASSERT_TRUE(a.ok());
        for (auto isa : kRowKernelIsas) {
            detail::limitRowKernel(isa);
            if (detail::activeRowKernel() != isa) continue;
            auto b = projectSh(env, img.data(), opt);
            ASSERT_TRUE(b.ok());
            ASSERT_EQ(a->rgb.size(), b->rgb.size());
            EXPECT_EQ(std::memcmp(a->rgb.data(), b->rgb.data(), a->rgb.size() * sizeof(a->rgb[0])), 0)
                << "order " << order << " build " << int(isa);
        }
    }
    detail::limitRowKernel(detail::RowKernelIsa::Avx512);
}

}  // namespace
}  // namespace probe
