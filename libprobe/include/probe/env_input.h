// SPDX-License-Identifier: Apache-2.0
// Environment-map files -> SH radiance: open (one file or six faces), detect the layout, convert
// colour to the working space, stream the rows through the projector. What shproject and
// irradiance share.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/image_io.h>
#include <probe/sh.h>
#include <probe/sun.h>

namespace probe {

/// What becomes of pixels with a negative finite channel (docs/cli.md#negative-pixels):
/// kept as they are (counted, with a warning), the negative channels set to 0, or an error.
enum class NegativePolicy { Keep, Zero, Error };

/// The pixels with a negative finite channel, of one environment (its files together).
struct NegativePixels {
    long long count = 0;
    int first_image = 0;  ///< the image (the face, for six files) of the first, in row order
    int first_x = -1, first_y = -1;
};

/// The warning of NegativePolicy::Keep: the count and the first position ("" when none).
std::string negativeWarning(const NegativePixels& n, const EnvLayout& layout);

struct EnvInputOptions {
    /// One path, or six face paths in the order +X -X +Y -Y +Z -Z (then layout is Faces).
    std::vector<std::string> paths;
    std::optional<Layout> layout;  ///< nullopt = auto-detect (docs/conventions.md#environment-map-layouts)
    std::optional<LatLongConvention> convention;  ///< overrides the detected convention
    /// Without `convention`, a lat-long input is read as this engine reads it, whatever its
    /// attributes say (docs/profiles.md#engine-mappings); its yaw goes first in the transform.
    std::optional<LatLongReading> reading;
    FrameOptions frame;
    std::string colorspace;  ///< "" = from the file
    std::string working_space = "lin_rec709";
    ReadOptions read;
    ProjectOptions project;
    /// Applied to the rows as they are read, after the colour conversion and before anything
    /// else sees them (-Inf is the non-finite policy's, not this one's).
    NegativePolicy negative = NegativePolicy::Keep;
    /// Rows per read, in a ring of two reads; 0 = EXR 64, else 8 on one thread, 2 in a ring of 16.
    int chunk_rows = 0;
    /// Set: the sun is extracted (docs/sun.md) and the residual is projected; the whole map is
    /// then read into memory (within read.max_pixels) instead of being streamed.
    std::optional<SunOptions> sun;
};

struct EnvProjection {
    ShCoeffs radiance;  ///< world frame, not windowed
    ProjectionStats stats;
    EnvLayout layout;           ///< width/height of one image (a face for Faces)
    ImageInfo info;             ///< of the first file
    std::string colorspace;     ///< the input colour space that was converted from
    glm::dmat3 transform{1.0};  ///< frameTransform(frame), with the reading's yaw when it applied
    LatLongSource latlong_source = LatLongSource::Default;  ///< for a lat-long input
    std::vector<std::string> warnings;                      ///< for people (LDR clipping, negative pixels)
    NegativePixels negative;  ///< as read (under NegativePolicy::Zero: before they were set to 0)
    std::optional<Sun> sun;   ///< EnvInputOptions::sun set and a sun found: radiance is the residual's
    std::string sun_reason;   ///< EnvInputOptions::sun set and no sun: why
};

/// Projects an environment file (or six faces) onto SH. Peak memory is O(width x rows in flight).
/// Errors: every error of openImage / detectLayout / validateLayout / colour conversion, and
/// NonFinite from the projection, InputInvalid for a negative pixel under NegativePolicy::Error;
/// Error::path names the offending file.
Result<EnvProjection> projectEnvironmentFile(const EnvInputOptions& opt);

/// Reads a whole environment (one file or six faces) into memory in the working space, with the
/// same layout detection and colour handling as projectEnvironmentFile (images concatenated).
struct EnvImage {
    EnvLayout layout;
    std::vector<float> rgb;  ///< imageCount(layout) images, RGB interleaved, row 0 on top
    ImageInfo info;
    std::string colorspace;
    glm::dmat3 transform{1.0};  ///< as EnvProjection::transform
    LatLongSource latlong_source = LatLongSource::Default;
    std::vector<std::string> warnings;
    NegativePixels negative;  ///< as read
};
/// `check`, when set, sees the layout once the files are open and before the pixels are allocated;
/// its error is returned as it is (a caller refuses an input too large for what it will do).
Result<EnvImage> readEnvironmentFile(const EnvInputOptions& opt,
                                     const std::function<Status(const EnvLayout&)>& check = {});

}  // namespace probe
