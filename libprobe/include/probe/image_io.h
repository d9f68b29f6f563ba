// SPDX-License-Identifier: Apache-2.0
// Image input and output. The only public seam to OpenEXR and (through a plugin loaded on
// demand) OpenImageIO:
//   - EXR through OpenEXR, streamed in scanline chunks;
//   - Radiance .hdr and PFM through libprobe's own streaming reader (hdr_reader.cpp);
//   - everything else (TIFF, PNG, JPEG, DDS with BC6H, ...) through the OpenImageIO plugin
//     `probe_oiio` (a shared module dlopen()ed on first use), so a process that reads only EXR or
//     .hdr never loads OpenImageIO.
// All readers deliver linear RGB float rows, top row first (data-window order); colour-space
// conversion is the caller's (color.h), from ImageInfo::colorspace.
#pragma once

#include <array>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include <probe/envmap_layout.h>
#include <probe/error.h>
#include <probe/exr_image.h>

namespace probe {

/// What a reader learnt from the file's header.
struct ImageInfo {
    std::string path;
    std::string format;  ///< "exr", "hdr", "pfm", or "oiio:<format>"
    int width = 0;
    int height = 0;
    int file_channels = 0;  ///< channels in the file (the reader always delivers RGB)
    LayoutHints hints;      ///< for detectLayout()
    /// Colour space of the delivered values, an OCIO colour-space name of color.h
    /// (lin_rec709 unless the file says otherwise; srgb_texture for 8/16-bit integer files).
    std::string colorspace = "lin_rec709";
    /// EXR `chromaticities` (rx ry gx gy bx by wx wy) when present.
    std::optional<std::array<float, 8>> chromaticities;
    bool ldr = false;       ///< integer-coded display-referred file (PNG, JPEG, 8/16-bit TIFF)
    double exposure = 1.0;  ///< Radiance EXPOSURE product that was divided out
    /// EXR string attributes of the part read (e.g. probe:layout, irradianceNormalization);
    /// empty for other formats.
    std::map<std::string, std::string> string_attributes;
};

struct ReadOptions {
    std::string channels;              ///< EXR layer or part ("" = first RGB(A) set); "name" or "part:N"
    long long max_pixels = 1LL << 30;  ///< refuse larger images before allocating
    int threads = 0;                   ///< decoder threads (OpenEXR global pool), 0 = hardware
};

/// A streaming reader. Rows must be requested in increasing order (y0 = 0, then y0 + count, ...).
class ImageReader {
public:
    virtual ~ImageReader() = default;
    const ImageInfo& info() const { return m_info; }
    /// Reads rows [y0, y0 + count) into out (width * count * 3 floats, RGB interleaved).
    /// Errors: ErrorCode::InputUnreadable for truncated/corrupt data.
    virtual Status readRows(int y0, int count, float* out) = 0;

protected:
    ImageInfo m_info;
};

/// Opens an image for streaming, choosing the reader from the file's magic bytes (not its name).
/// Errors: InputUnreadable (missing, empty, truncated, wrong magic), InputInvalid (zero or
/// absurd dimensions, more than max_pixels), Unsupported, NotBuilt (OIIO plugin not available).
Result<std::unique_ptr<ImageReader>> openImage(const std::string& path, const ReadOptions& opt = {});

/// An in-memory float image, RGB interleaved, row 0 on top.
struct Image {
    int width = 0;
    int height = 0;
    std::vector<float> rgb;
    ImageInfo info;
};

/// Reads a whole image (openImage + readRows).
Result<Image> readImage(const std::string& path, const ReadOptions& opt = {});

// ---------------------------------------------------------------------------------------------
// Output

/// Writes an EXR atomically: `<out>.<random>.tmp` beside the target, renamed over it on success,
/// removed on failure. Errors: ErrorCode::OutputFailed.
Status writeExrAtomic(const std::string& path, const ExrImage& image);

/// Writes text atomically, the same way. Errors: ErrorCode::OutputFailed.
Status writeTextAtomic(const std::string& path, const std::string& text);

/// A set of outputs committed together: each file is written to a temporary beside its target;
/// commit() renames them all in the order they were added; the destructor removes any
/// temporaries left (on failure or when commit() was never called).
class AtomicFileSet {
public:
    AtomicFileSet() = default;
    ~AtomicFileSet();
    AtomicFileSet(const AtomicFileSet&) = delete;
    AtomicFileSet& operator=(const AtomicFileSet&) = delete;
    /// A fresh temporary path beside `target` (the file is not created).
    std::string add(const std::string& target);
    Status commit();

private:
    std::vector<std::pair<std::string, std::string>> m_files;  // (temporary, target)
    bool m_committed = false;
};

/// Writes an EXR to an explicit path (no rename); used with AtomicFileSet.
/// Errors: ErrorCode::OutputFailed; ErrorCode::InvalidArgument for an inconsistent ExrImage
/// (plane sizes that do not match width x height, empty or duplicate channel names) — also for
/// writeExrAtomic.
Status writeExr(const std::string& path, const ExrImage& image);

}  // namespace probe
