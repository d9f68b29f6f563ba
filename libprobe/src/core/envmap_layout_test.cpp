// SPDX-License-Identifier: Apache-2.0
#include <probe/envmap_layout.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <random>
#include <utility>

#include <gtest/gtest.h>

#include <OpenEXR/ImfEnvmap.h>

namespace probe {
namespace {

constexpr double kPi = std::numbers::pi;
// Solid angles are exact integrals: their sum differs from 4 pi only by rounding.
constexpr double kSolidAngleSumTol = 1e-12;

// Neumaier-compensated sum, so that the test measures the texel values and not the summation.
double solidAngleSum(const EnvLayout& env) {
    double s = 0.0, comp = 0.0;
    for (int im = 0; im < imageCount(env); ++im)
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i) {
                const double v = texelGeometry(env, im, i, j).solid_angle, t = s + v;
                comp += std::abs(s) >= std::abs(v) ? (s - t) + v : (v - t) + s;
                s = t;
            }
    return s + comp;
}

EnvLayout make(Layout l, int w, int h, LatLongConvention c = LatLongConvention::Gltf) {
    EnvLayout e;
    e.layout = l;
    e.width = w;
    e.height = h;
    e.convention = c;
    return e;
}

TEST(EnvLayout, SolidAnglesSumTo4PiForAwkwardSizes) {
    const std::vector<EnvLayout> cases = {
        make(Layout::LatLong, 14, 7),
        make(Layout::LatLong, 2, 1),
        make(Layout::LatLong, 512, 256),
        make(Layout::LatLong, 14, 7, LatLongConvention::OpenExr),
        make(Layout::LatLong, 2, 1, LatLongConvention::OpenExr),
        make(Layout::LatLong, 4, 2, LatLongConvention::OpenExr),
        make(Layout::LatLong, 256, 128, LatLongConvention::OpenExr),
        make(Layout::Angular, 3, 3),
        make(Layout::Angular, 1, 1),
        make(Layout::Angular, 2, 2),
        make(Layout::Angular, 128, 128),
        make(Layout::Angular, 101, 101),
        make(Layout::MirrorBall, 3, 3),
        make(Layout::MirrorBall, 1, 1),
        make(Layout::MirrorBall, 2, 2),
        make(Layout::MirrorBall, 256, 256),
        make(Layout::HCross, 12, 9),
        make(Layout::HCross, 4, 3),
        make(Layout::VCross, 3, 4),
        make(Layout::VCross, 30, 40),
        make(Layout::HStrip, 6, 1),
        make(Layout::VStrip, 5, 30),
        make(Layout::Cube3x2, 9, 6),
        make(Layout::Faces, 1, 1),
        make(Layout::Faces, 7, 7),
        make(Layout::ExrCube, 1, 6),
        make(Layout::ExrCube, 2, 12),
        make(Layout::ExrCube, 9, 54),
    };
    for (const EnvLayout& e : cases) {
        ASSERT_TRUE(validateLayout(e).ok()) << layoutName(e.layout) << " " << e.width << "x" << e.height;
        EXPECT_NEAR(solidAngleSum(e), 4.0 * kPi, kSolidAngleSumTol)
            << layoutName(e.layout) << "/" << conventionName(e.convention) << " " << e.width << "x" << e.height;
    }
}

// TexelGeometryTable is texelGeometry() bit for bit, for every layout, every image and texel
// (the cube layouts take their solid angles from a per-face table).
TEST(EnvLayout, TexelGeometryTableEqualsTexelGeometry) {
    const std::vector<EnvLayout> cases = {
        make(Layout::LatLong, 14, 7), make(Layout::LatLong, 14, 7, LatLongConvention::OpenExr),
        make(Layout::Angular, 9, 9),  make(Layout::MirrorBall, 8, 8),
        make(Layout::HCross, 12, 9),  make(Layout::HCross, 20, 15),
        make(Layout::VCross, 15, 20), make(Layout::HStrip, 30, 5),
        make(Layout::VStrip, 7, 42),  make(Layout::Cube3x2, 9, 6),
        make(Layout::Faces, 1, 1),    make(Layout::Faces, 7, 7),
        make(Layout::ExrCube, 3, 18),
    };
    for (const EnvLayout& e : cases) {
        ASSERT_TRUE(validateLayout(e).ok()) << layoutName(e.layout);
        const TexelGeometryTable table(e);
        for (int im = 0; im < imageCount(e); ++im)
            for (int j = 0; j < e.height; ++j)
                for (int i = 0; i < e.width; ++i) {
                    const TexelGeometry a = texelGeometry(e, im, i, j), b = table(im, i, j);
                    ASSERT_EQ(std::memcmp(&a.dir, &b.dir, sizeof a.dir), 0)
                        << layoutName(e.layout) << " " << i << "," << j;
                    ASSERT_EQ(std::memcmp(&a.solid_angle, &b.solid_angle, sizeof a.solid_angle), 0)
                        << layoutName(e.layout) << " " << i << "," << j;
                }
    }
}

TEST(EnvLayout, GltfLatLongOrientation) {
    const EnvLayout e = make(Layout::LatLong, 400, 200);
    // Image centre = +X; u = 3/4 is +Z; top row is +Y.
    auto near = [](glm::dvec3 a, glm::dvec3 b, double tol) { return glm::length(a - b) < tol; };
    EXPECT_TRUE(near(texelGeometry(e, 0, 200, 100).dir, {1, 0, 0}, 0.02));
    EXPECT_TRUE(near(texelGeometry(e, 0, 300, 100).dir, {0, 0, 1}, 0.02));
    EXPECT_TRUE(near(texelGeometry(e, 0, 100, 100).dir, {0, 0, -1}, 0.02));
    EXPECT_GT(texelGeometry(e, 0, 17, 0).dir.y, 0.9999);
    EXPECT_LT(texelGeometry(e, 0, 17, 199).dir.y, -0.9999);
}

TEST(EnvLayout, OpenExrLatLongCallsTheLibrary) {
    const EnvLayout e = make(Layout::LatLong, 64, 32, LatLongConvention::OpenExr);
    const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(63, 31));
    for (int j = 0; j < 32; j += 5)
        for (int i = 0; i < 64; i += 3) {
            const Imath::V3f d = Imf::LatLongMap::direction(dw, Imath::V2f(float(i), float(j)));
            const glm::dvec3 g = texelGeometry(e, 0, i, j).dir;
            EXPECT_NEAR(g.x, d.x / d.length(), 1e-6);
            EXPECT_NEAR(g.y, d.y / d.length(), 1e-6);
            EXPECT_NEAR(g.z, d.z / d.length(), 1e-6);
        }
    // Centre column (border sampling: column (W-1)/2 = 31.5 is +Z) and the top row is +Y.
    const glm::dvec3 c = 0.5 * (texelGeometry(e, 0, 31, 16).dir + texelGeometry(e, 0, 32, 15).dir);
    EXPECT_GT(glm::normalize(c).z, 0.99);
    EXPECT_NEAR(texelGeometry(e, 0, 5, 0).dir.y, 1.0, 1e-6);
}

TEST(EnvLayout, OpenExrCubeCallsTheLibrary) {
    for (int n : {1, 2, 5, 16}) {
        const EnvLayout e = make(Layout::ExrCube, n, 6 * n);
        const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(n - 1, 6 * n - 1));
        for (int f = 0; f < 6; ++f)
            for (int y = 0; y < n; ++y)
                for (int x = 0; x < n; ++x) {
                    // The library's own forward mapping: face position -> pixel and direction.
                    const Imf::CubeMapFace face = Imf::CubeMapFace(f);
                    const Imath::V2f pif{float(x), float(y)};
                    const Imath::V2f p = Imf::CubeMap::pixelPosition(face, dw, pif);
                    const Imath::V3f d = Imf::CubeMap::direction(face, dw, pif).normalized();
                    const glm::dvec3 g = texelGeometry(e, 0, int(std::lround(p.x)), int(std::lround(p.y))).dir;
                    EXPECT_NEAR(g.x, d.x, 1e-6) << n << " " << f << " " << x << "," << y;
                    EXPECT_NEAR(g.y, d.y, 1e-6);
                    EXPECT_NEAR(g.z, d.z, 1e-6);
                }
    }
}

TEST(EnvLayout, CubeFaceTableAndInverse) {
    // Face centres are the axes.
    const glm::dvec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (int f = 0; f < 6; ++f) EXPECT_LT(glm::length(cubeFaceDirection(f, 0.5, 0.5) - axes[f]), 1e-15);
    // Spot checks of the face table of docs/conventions.md#environment-map-layouts: +X at (s,t) = (0,0): (1, -b, -a)
    // with a = b = -1 -> (1, 1, 1).
    EXPECT_LT(glm::length(cubeFaceDirection(0, 0, 0) - glm::normalize(glm::dvec3(1, 1, 1))), 1e-15);
    EXPECT_LT(glm::length(cubeFaceDirection(2, 0, 0) - glm::normalize(glm::dvec3(-1, 1, -1))), 1e-15);
    EXPECT_LT(glm::length(cubeFaceDirection(4, 1, 1) - glm::normalize(glm::dvec3(1, -1, 1))), 1e-15);
    EXPECT_LT(glm::length(cubeFaceDirection(5, 1, 0) - glm::normalize(glm::dvec3(-1, 1, -1))), 1e-15);
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.001, 0.999);
    for (int f = 0; f < 6; ++f)
        for (int k = 0; k < 50; ++k) {
            const double s = u(rng), t = u(rng);
            int f2;
            double s2, t2;
            cubeFaceCoords(cubeFaceDirection(f, s, t), f2, s2, t2);
            EXPECT_EQ(f, f2);
            EXPECT_NEAR(s, s2, 1e-12);
            EXPECT_NEAR(t, t2, 1e-12);
        }
}

TEST(EnvLayout, CrossCells) {
    const EnvLayout h = make(Layout::HCross, 40, 30);    // face 10
    EXPECT_GT(texelGeometry(h, 0, 15, 5).dir.y, 0.9);    // +Y at (1,0)
    EXPECT_LT(texelGeometry(h, 0, 5, 15).dir.x, -0.9);   // -X at (0,1)
    EXPECT_GT(texelGeometry(h, 0, 15, 15).dir.z, 0.9);   // +Z at (1,1)
    EXPECT_GT(texelGeometry(h, 0, 25, 15).dir.x, 0.9);   // +X at (2,1)
    EXPECT_LT(texelGeometry(h, 0, 35, 15).dir.z, -0.9);  // -Z at (3,1)
    EXPECT_LT(texelGeometry(h, 0, 15, 25).dir.y, -0.9);  // -Y at (1,2)
    EXPECT_EQ(texelGeometry(h, 0, 5, 5).solid_angle, 0.0);
    // The vertical cross stores -Z rotated 180 degrees: its top-left texel is the -Z face's
    // bottom-right texel, direction (-a, -b, -1) with a = b = +1 -> (-1, -1, -1).
    const EnvLayout v = make(Layout::VCross, 30, 40);
    const glm::dvec3 d = texelGeometry(v, 0, 10, 30).dir;
    EXPECT_LT(glm::length(d - glm::normalize(glm::dvec3(-0.9, -0.9, -1))), 1e-12);
}

TEST(EnvLayout, DiskLayoutsOrientation) {
    const EnvLayout a = make(Layout::Angular, 101, 101);
    EXPECT_GT(texelGeometry(a, 0, 50, 50).dir.z, 0.9999);
    // Half-way to the right rim: r = 1/2 -> theta = 90 degrees, direction +X.
    EXPECT_GT(texelGeometry(a, 0, 75, 50).dir.x, 0.99);
    EXPECT_GT(texelGeometry(a, 0, 50, 25).dir.y, 0.99);
    EXPECT_EQ(texelGeometry(a, 0, 0, 0).solid_angle, 0.0);
    const EnvLayout m = make(Layout::MirrorBall, 101, 101);
    EXPECT_GT(texelGeometry(m, 0, 50, 50).dir.z, 0.9999);
    // Mirror ball at r = sqrt(1/2): n_z = sqrt(1/2), d = (2 * 0.5, 0, 0) = +X.
    const int i = int(std::lround((std::sqrt(0.5) + 1.0) * 0.5 * 101 - 0.5));
    EXPECT_GT(texelGeometry(m, 0, i, 50).dir.x, 0.99);
    // Mirror-ball interior texels weigh exactly 4 (2/N)^2.
    EXPECT_NEAR(texelGeometry(m, 0, 50, 50).solid_angle, 4.0 * (2.0 / 101) * (2.0 / 101), 1e-17);
}

TEST(EnvLayout, DirectionToPixelInvertsTexelGeometry) {
    const std::vector<EnvLayout> cases = {
        make(Layout::LatLong, 64, 32),   make(Layout::LatLong, 64, 32, LatLongConvention::OpenExr),
        make(Layout::HCross, 32, 24),    make(Layout::VCross, 24, 32),
        make(Layout::HStrip, 48, 8),     make(Layout::VStrip, 8, 48),
        make(Layout::Cube3x2, 24, 16),   make(Layout::Faces, 8, 8),
        make(Layout::ExrCube, 8, 48),    make(Layout::Angular, 32, 32),
        make(Layout::MirrorBall, 32, 32)};
    for (const EnvLayout& e : cases)
        for (int im = 0; im < imageCount(e); ++im)
            for (int j = 0; j < e.height; ++j)
                for (int i = 0; i < e.width; ++i) {
                    const TexelGeometry g = texelGeometry(e, im, i, j);
                    if (g.solid_angle <= 0) continue;
                    // OpenEXR border sampling: the first/last rows sit on the poles and the
                    // first/last columns on the same meridian, so the inverse is not unique there.
                    if (e.layout == Layout::LatLong && e.convention == LatLongConvention::OpenExr &&
                        (j == 0 || j == e.height - 1 || i == 0 || i == e.width - 1))
                        continue;
                    // OpenEXR cube border sampling: face-edge texels lie on the cube's edges,
                    // shared with the neighbouring face.
                    if (e.layout == Layout::ExrCube &&
                        (i == 0 || i == e.width - 1 || j % e.width == 0 || j % e.width == e.width - 1))
                        continue;
                    // Rim texels of disk layouts use the centroid of texel ∩ disk: skip them.
                    if ((e.layout == Layout::Angular || e.layout == Layout::MirrorBall)) {
                        const double a = 2.0 * (i + 0.5) / e.width - 1, b = 1 - 2.0 * (j + 0.5) / e.height;
                        if (std::hypot(std::abs(a) + 1.0 / e.width, std::abs(b) + 1.0 / e.height) > 1.0) continue;
                    }
                    int im2;
                    double x, y;
                    ASSERT_TRUE(directionToPixel(e, g.dir, im2, x, y));
                    EXPECT_EQ(im2, im);
                    EXPECT_EQ(int(std::floor(x)), i)
                        << layoutName(e.layout) << conventionName(e.convention) << " " << i << "," << j;
                    EXPECT_EQ(int(std::floor(y)), j) << layoutName(e.layout) << " " << i << "," << j;
                }
}

// directionToPixel evaluates OpenEXR's LatLongMap::pixelPosition and CubeMap::faceAndPixelPosition
// + pixelPosition in double (envmap_layout.cpp, docs/conventions.md); the library works in
// float. Its float evaluation of a few divisions/trig functions on |d| = 1 and n <= 64 moves a
// pixel position by < 64 * 2^-23 * (a few ulps) ~ 3e-5: 1e-4 bounds that with margin while still
// catching any wrong face orientation (off by >= 1 pixel) or a missing half-pixel shift (0.5).
constexpr double kFloatLibraryPixelTol = 1e-4;

TEST(EnvLayout, OpenExrCubeDirectionToPixelMatchesTheLibrary) {
    std::mt19937 rng(11);
    std::normal_distribution<double> g(0.0, 1.0);
    for (int n : {1, 2, 5, 16, 64}) {
        const EnvLayout e = make(Layout::ExrCube, n, 6 * n);
        const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(n - 1, 6 * n - 1));
        int checked = 0;
        for (int k = 0; k < 400; ++k) {
            const glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
            const double a[3] = {std::abs(d.x), std::abs(d.y), std::abs(d.z)};
            // Near a cube edge float and double may pick different faces: skip those.
            const double major = std::max({a[0], a[1], a[2]});
            const double second = a[0] + a[1] + a[2] - major - std::min({a[0], a[1], a[2]});
            if (major - second < 1e-4) continue;
            Imf::CubeMapFace face;
            Imath::V2f pif;
            Imf::CubeMap::faceAndPixelPosition(Imath::V3f(float(d.x), float(d.y), float(d.z)), dw, face, pif);
            const Imath::V2f p = Imf::CubeMap::pixelPosition(face, dw, pif);
            int im;
            double x, y;
            ASSERT_TRUE(directionToPixel(e, d, im, x, y));
            EXPECT_EQ(im, 0);
            EXPECT_NEAR(x, p.x + 0.5, kFloatLibraryPixelTol) << n << " face " << int(face);
            EXPECT_NEAR(y, p.y + 0.5, kFloatLibraryPixelTol) << n << " face " << int(face);
            ++checked;
        }
        EXPECT_GT(checked, 300) << n;
    }
    // Every face, on a grid of face positions (integers and halves): the library's own forward
    // map (position -> direction, position -> pixel) and our inverse must meet at that pixel.
    for (int n : {2, 5, 16}) {
        const EnvLayout e = make(Layout::ExrCube, n, 6 * n);
        const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(n - 1, 6 * n - 1));
        for (int f = 0; f < 6; ++f)
            for (double px = 0.5; px < n - 1; px += 0.5)
                for (double py = 0.5; py < n - 1; py += 0.5) {  // interior: on one face only
                    const Imf::CubeMapFace face = Imf::CubeMapFace(f);
                    const Imath::V2f pif{float(px), float(py)};
                    const Imath::V3f d = Imf::CubeMap::direction(face, dw, pif);
                    const Imath::V2f p = Imf::CubeMap::pixelPosition(face, dw, pif);
                    int im;
                    double x, y;
                    ASSERT_TRUE(directionToPixel(e, glm::dvec3(d.x, d.y, d.z), im, x, y));
                    EXPECT_NEAR(x, p.x + 0.5, kFloatLibraryPixelTol) << n << " " << f << " " << px << "," << py;
                    EXPECT_NEAR(y, p.y + 0.5, kFloatLibraryPixelTol) << n << " " << f << " " << px << "," << py;
                }
    }
}

TEST(EnvLayout, OpenExrLatLongDirectionToPixelMatchesTheLibrary) {
    std::mt19937 rng(13);
    std::normal_distribution<double> g(0.0, 1.0);
    for (auto [w, h] : {std::pair{64, 32}, std::pair{2, 1}, std::pair{1, 1}, std::pair{50, 25}}) {
        const EnvLayout e = make(Layout::LatLong, w, h, LatLongConvention::OpenExr);
        const Imath::Box2i dw(Imath::V2i(0, 0), Imath::V2i(w - 1, h - 1));
        for (int k = 0; k < 400; ++k) {
            glm::dvec3 d = glm::normalize(glm::dvec3(g(rng), g(rng), g(rng)));
            if (k == 0) d = {0, 1, 0};  // the poles (longitude 0 by definition)
            if (k == 1) d = {0, -1, 0};
            // The seam at longitude +-pi (x = 0, z < 0): float and double may land on either side.
            if (d.z < 0 && std::abs(d.x) < 1e-4) continue;
            const Imath::V2f p = Imf::LatLongMap::pixelPosition(dw, Imath::V3f(float(d.x), float(d.y), float(d.z)));
            int im;
            double x, y;
            ASSERT_TRUE(directionToPixel(e, d, im, x, y));
            EXPECT_NEAR(x, p.x + 0.5, kFloatLibraryPixelTol) << w << "x" << h << " " << k;
            EXPECT_NEAR(y, p.y + 0.5, kFloatLibraryPixelTol) << w << "x" << h << " " << k;
        }
    }
}

TEST(EnvLayout, FrameTransform) {
    FrameOptions f;
    f.rotate_y_deg = 90;
    // 90 degrees about +Y moves the gltf image centre +X to -Z.
    EXPECT_LT(glm::length(frameTransform(f) * glm::dvec3(1, 0, 0) - glm::dvec3(0, 0, -1)), 1e-15);
    FrameOptions z;
    z.up_z = true;  // (x, y, z) -> (x, z, -y): a Z-up map's zenith becomes +Y
    EXPECT_LT(glm::length(frameTransform(z) * glm::dvec3(0, 0, 1) - glm::dvec3(0, 1, 0)), 1e-15);
    EXPECT_LT(glm::length(frameTransform(z) * glm::dvec3(0, 1, 0) - glm::dvec3(0, 0, -1)), 1e-15);
    FrameOptions x;
    x.flip_x = true;
    x.rotate_y_deg = 90;  // flip after rotate: +X -> -Z -> -Z; +Z -> +X -> -X
    EXPECT_LT(glm::length(frameTransform(x) * glm::dvec3(0, 0, 1) - glm::dvec3(-1, 0, 0)), 1e-15);
    FrameOptions q;
    q.rotate = glm::dquat(std::cos(kPi / 4), 0, std::sin(kPi / 4), 0);  // 90 degrees about +Y
    EXPECT_LT(glm::length(frameTransform(q) * glm::dvec3(1, 0, 0) - glm::dvec3(0, 0, -1)), 1e-15);
}

TEST(EnvLayout, DetectLayoutOrder) {
    LayoutHints none;
    EXPECT_EQ(detectLayout(none, 200, 100)->layout, Layout::LatLong);
    EXPECT_EQ(detectLayout(none, 200, 100)->convention, LatLongConvention::Gltf);
    EXPECT_EQ(detectLayout(none, 40, 30)->layout, Layout::HCross);
    EXPECT_EQ(detectLayout(none, 30, 40)->layout, Layout::VCross);
    EXPECT_EQ(detectLayout(none, 60, 10)->layout, Layout::HStrip);
    EXPECT_EQ(detectLayout(none, 10, 60)->layout, Layout::VStrip);
    auto sq = detectLayout(none, 64, 64);
    ASSERT_FALSE(sq.ok());
    // the library names no option: the hint says what to change (docs/architecture.md#the-dependency-rule)
    EXPECT_EQ(sq.error().message, "square image is ambiguous (angular or mirror ball)");
    EXPECT_EQ(sq.error().hint, ErrorHint::LayoutSquare);
    EXPECT_EQ(detectLayout(none, 90, 30).error().hint, ErrorHint::Layout);
    EXPECT_FALSE(detectLayout(none, 90, 30).ok());
    LayoutHints exr;
    exr.exr_envmap = 0;
    EXPECT_EQ(detectLayout(exr, 200, 100)->convention, LatLongConvention::OpenExr);
    exr.exr_envmap = 1;
    EXPECT_EQ(detectLayout(exr, 10, 60)->layout, Layout::ExrCube);
    // probe:* attributes win over the OpenEXR envmap attribute.
    exr.probe_layout = "latlong";
    exr.probe_convention = "gltf";
    EXPECT_FALSE(detectLayout(exr, 10, 60).ok());  // 1:6 is not a lat-long: a clear error
    EXPECT_EQ(detectLayout(exr, 200, 100)->convention, LatLongConvention::Gltf);
    LayoutHints probe_angular;
    probe_angular.probe_layout = "angular";
    EXPECT_EQ(detectLayout(probe_angular, 64, 64)->layout, Layout::Angular);
    LayoutHints dds;
    dds.dds_cubemap = true;
    dds.textureformat = "CubeFace Environment";
    EXPECT_EQ(detectLayout(dds, 256, 1536)->layout, Layout::VStrip);
    LayoutHints oiio3x2;
    oiio3x2.textureformat = "CubeFace Environment";
    EXPECT_EQ(detectLayout(oiio3x2, 96, 64)->layout, Layout::Cube3x2);
}

}  // namespace
}  // namespace probe
