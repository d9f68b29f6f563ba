// SPDX-License-Identifier: Apache-2.0
// Environment-map layouts: texel <-> direction, exact texel solid angles, frame adjustments and
// layout auto-detection.
//
// Conventions (docs/conventions.md#world-frame, #environment-map-layouts)
// ------------------------------------------------
// World frame: glTF's — right-handed, +Y up. Directions are unit vectors d = (x, y, z), and the
// direction stored for a texel is the direction the light *arrives from* (what
// `texture(samplerCube, d)` returns in a GL shader).
//
// Pixel (i, j): column i left->right, row j top->bottom of the data window; sampled at the pixel
// centre u = (i + 0.5)/W, v = (j + 0.5)/H unless said otherwise.
//
//   latlong / gltf    W = 2H. theta = pi v from +Y, phi = 2 pi (u - 1/2),
//                     d = (sin t cos p, cos t, sin t sin p). Image centre = +X, u = 3/4 is +Z,
//                     top row +Y; the seam (u = 0 and 1) is -X.
//   latlong / openexr Imf::LatLongMap::direction (border sampling: pixel i sits at longitude
//                     +pi - 2 pi i/(W-1); +Z at the centre, left edge -Z, top row +Y).
//   cube (GL)         face texel centre (s, t), row 0 on top; a = 2s-1, b = 2t-1,
//                     +X (1,-b,-a) -X (-1,-b,a) +Y (a,1,b) -Y (a,-1,-b) +Z (a,-b,1) -Z (-a,-b,-1)
//
//                        hcross (4:3)                 vcross (3:4)
//                        .    +Y   .    .             .    +Y   .
//                        -X   +Z   +X   -Z            -X   +Z   +X
//                        .    -Y   .    .             .    -Y   .
//                                                     .    -Z*  .     (* rotated 180 degrees)
//
//                     hstrip 6:1 / vstrip 1:6: +X -X +Y -Y +Z -Z, left->right / top->bottom.
//                     cube3x2 (OpenImageIO "CubeFace Environment"): +X -X +Y on the top row,
//                     -Y +Z -Z below, GL face orientation.
//                     faces: six square files in the order +X -X +Y -Y +Z -Z.
//   exrcube           Imf::CubeMap (1:6 strip, its own face orientation, border sampling).
//   angular           (a, b) = (2u-1, 1-2v), r = |(a,b)| <= 1, theta = pi r,
//                     d = (a sin(theta)/r, b sin(theta)/r, cos(theta)): centre +Z, rim -Z.
//   mirrorball        n = (a, b, sqrt(1-r^2)), d = (2 n_z a, 2 n_z b, 2 n_z^2 - 1).
//
// Texel solid angles are exact integrals (they sum to 4 pi to rounding); see texelSolidAngle().
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include <probe/error.h>

namespace probe {

enum class Layout { LatLong, HCross, VCross, HStrip, VStrip, Cube3x2, Faces, ExrCube, Angular, MirrorBall };
enum class LatLongConvention { Gltf, OpenExr };

/// The CLI name of a layout ("latlong", "hcross", ..., "faces", "exrcube", "angular", "mirrorball").
std::string_view layoutName(Layout layout);
std::optional<Layout> parseLayout(std::string_view name);
std::string_view conventionName(LatLongConvention c);
std::optional<LatLongConvention> parseConvention(std::string_view name);

/// A layout bound to an image size. For Layout::Faces, width = height = the face size and the
/// map is six such images (face index 0..5 = +X -X +Y -Y +Z -Z).
struct EnvLayout {
    Layout layout = Layout::LatLong;
    LatLongConvention convention = LatLongConvention::Gltf;
    int width = 0;
    int height = 0;
};

/// Checks that width/height fit the layout (2:1 lat-long, 4:3 hcross, ...).
/// Errors: ErrorCode::InputInvalid with a message that states the expected shape.
Status validateLayout(const EnvLayout& env);

/// Number of separate images the layout is stored in (6 for Faces, else 1).
inline int imageCount(const EnvLayout& env) { return env.layout == Layout::Faces ? 6 : 1; }

/// The edge length of a cube face for cube layouts (0 for the others).
int cubeFaceSize(const EnvLayout& env);

/// Geometry of one texel: the direction light arrives from (unit, in the layout's own frame,
/// before any frame adjustment) and its exact solid angle in steradians. Texels that are not part
/// of the map (empty cross cells, outside the angular/mirror-ball disk) have solid_angle 0.
struct TexelGeometry {
    glm::dvec3 dir{0.0, 0.0, 1.0};
    double solid_angle = 0.0;
};

/// Geometry of texel (i, j) of image `image` (0 unless Layout::Faces).
/// Precondition: validateLayout(env) succeeded and (i, j) is inside the image.
TexelGeometry texelGeometry(const EnvLayout& env, int image, int i, int j);

/// texelGeometry() for many texels of one layout, bit for bit the same, faster where texels
/// share work: the GL cube layouts (every face has the same solid angles, so they are computed
/// once per face texel instead of once per image texel). Cheap to build for the other layouts.
class TexelGeometryTable {
public:
    /// Precondition: validateLayout(env) succeeded.
    explicit TexelGeometryTable(const EnvLayout& env);
    /// Equals texelGeometry(env, image, i, j).
    TexelGeometry operator()(int image, int i, int j) const;

private:
    EnvLayout m_env;
    int m_n = 0;                             ///< GL cubes: the face size
    std::vector<double> m_cube_solid_angle;  ///< GL cubes: [fj * n + fi]
};

/// GL cube-map direction (normalised) for face f (0..5 = +X -X +Y -Y +Z -Z) at face coordinates
/// (s, t) in [0,1]^2, row 0 on top (the face table of docs/conventions.md#environment-map-layouts).
glm::dvec3 cubeFaceDirection(int face, double s, double t);

/// Inverse of cubeFaceDirection: the face (major-axis rule) and (s, t) in [0,1]^2.
void cubeFaceCoords(const glm::dvec3& d, int& face, double& s, double& t);

/// Exact solid angle of the face rectangle [a0,a1]x[b0,b1] (face-plane coordinates in [-1,1]) of
/// a unit cube face: the atan2(xy, sqrt(x^2+y^2+1)) area-element formula.
double cubeRectSolidAngle(double a0, double a1, double b0, double b1);

/// Continuous pixel position (x, y in pixels, pixel centres at +0.5) and image index of the
/// texel that direction d (layout frame) falls in. Returns false for directions that the layout
/// cannot represent (never for full-sphere layouts).
bool directionToPixel(const EnvLayout& env, const glm::dvec3& d, int& image, double& x, double& y);

/// Frame adjustments, applied to directions in this order: --up z, --rotate-y, --rotate, --flip-x.
struct FrameOptions {
    bool up_z = false;                 ///< (x, y, z) -> (x, z, -y)
    double rotate_y_deg = 0.0;         ///< right-hand rule about +Y
    std::optional<glm::dquat> rotate;  ///< applied after rotate_y
    bool flip_x = false;               ///< x -> -x, last
    /// Applied before all the above: a turn about +Y (right-hand rule, degrees) that is part of
    /// how an engine reads a lat-long file (LatLongReading; docs/profiles.md#engine-mappings).
    double reading_yaw_deg = 0.0;
};

/// The 3x3 matrix T with d_world = T d_layout (recorded as convention.transform).
glm::dmat3 frameTransform(const FrameOptions& frame);

/// How an engine's own loader maps a lat-long file to directions of the glTF frame
/// (docs/profiles.md#engine-mappings): a convention, then a turn about +Y (right-hand rule).
struct LatLongReading {
    LatLongConvention convention = LatLongConvention::Gltf;
    double yaw_deg = 0.0;
};

/// Where the lat-long convention of an input came from (docs/conventions.md#environment-map-layouts).
enum class LatLongSource {
    Option,  ///< --latlong-convention
    Engine,  ///< the reading of the engine whose format is written (LatLongReading)
    File,    ///< the file's own attributes (probe:latlongConvention, OpenEXR envmap)
    Default  ///< none of these: gltf
};
std::string_view latLongSourceName(LatLongSource s);

/// What an image file says about its layout (filled by image_io).
struct LayoutHints {
    std::string probe_layout;      ///< string attribute "probe:layout"
    std::string probe_convention;  ///< string attribute "probe:latlongConvention"
    int exr_envmap = -1;           ///< OpenEXR envmap attribute: 0 latlong, 1 cube, -1 absent
    std::string textureformat;     ///< OpenImageIO "textureformat"
    bool dds_cubemap = false;      ///< DDS cube map (OpenImageIO presents it as a 1:6 strip)
};

/// Auto-detection (docs/conventions.md#environment-map-layouts), first match wins: probe:* attributes, OpenEXR envmap,
/// OpenImageIO textureformat / DDS cube maps, then the aspect ratio. A square image is refused (ambiguous: angular or
/// mirrorball) with a message naming --layout. Errors: ErrorCode::InputInvalid.
Result<EnvLayout> detectLayout(const LayoutHints& hints, int width, int height);

}  // namespace probe
