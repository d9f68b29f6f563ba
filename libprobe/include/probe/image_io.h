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
#include <cstdint>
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

/// InputUnreadable unless `path` is a regular file (a pipe, device or socket cannot be read
/// twice or seeked: the message says "not seekable"). Every image reader checks it.
Status checkRegularFile(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Output (docs/reliability.md#outputs)
//
// Every output goes through an AtomicFileSet:
//   - a regular file (new or existing) is written to `<target>.<random>.tmp` beside it and
//     renamed over it on commit; a symbolic link is followed and the file it names is replaced
//     that way, the link kept;
//   - "-" is standard output; a character device, FIFO or socket is written directly (opened
//     without O_CREAT or O_TRUNC, never replaced). Their data is staged in a private temporary
//     in $TMPDIR and copied on commit, before any rename, so a failing stream leaves every
//     regular output untouched;
//   - a directory or block device target is refused (OutputFailed); an output that is the same
//     file as an input (device and inode) or that the set already has is refused
//     (InvalidArgument, exit 1);
//   - errors name the target, never the temporary.

namespace detail {
enum class OutputKind { Regular, Stream, Stdout };
struct OutputTarget {
    std::string requested;  ///< the name the caller gave
    std::string resolved;   ///< after symbolic links
    OutputKind kind = OutputKind::Regular;
};
Result<OutputTarget> resolveOutputTarget(const std::string& requested);
}  // namespace detail

/// Writes an EXR atomically (a set of one file; `inputs` as AtomicFileSet::setInputs()).
/// Errors: ErrorCode::OutputFailed, InvalidArgument (see AtomicFileSet).
Status writeExrAtomic(const std::string& path, const ExrImage& image, const std::vector<std::string>& inputs = {});

/// Writes text atomically, the same way. Errors: ErrorCode::OutputFailed, InvalidArgument.
Status writeTextAtomic(const std::string& path, const std::string& text, const std::vector<std::string>& inputs = {});

/// A set of outputs committed together: each file is written to a temporary; commit() copies
/// the stream targets, then renames the rest in the order they were added, holding an advisory
/// lock (flock) on each target folder so that concurrent runs commit one set after the other;
/// the destructor removes any temporaries left (on failure or when commit() was never called).
class AtomicFileSet {
public:
    AtomicFileSet() = default;
    ~AtomicFileSet();
    AtomicFileSet(const AtomicFileSet&) = delete;
    AtomicFileSet& operator=(const AtomicFileSet&) = delete;
    /// Inputs of the run: an output that is the same file as one of them is refused. Call before add().
    void setInputs(const std::vector<std::string>& inputs);
    /// A fresh temporary (created empty) to write the data of `target` to. A refused target is
    /// remembered and reported by commit() (and by addText()/addExr()).
    std::string add(const std::string& target);
    /// add() and write `text` (or an EXR) to the temporary.
    Status addText(const std::string& target, const std::string& text);
    Status addExr(const std::string& target, const ExrImage& image);
    Status commit();

private:
    struct Entry {
        std::string tmp;
        detail::OutputTarget target;
    };
    struct Input {
        std::string path;
        uint64_t dev = 0, ino = 0;
    };
    Status check(const detail::OutputTarget& t) const;
    std::vector<Entry> m_files;
    std::vector<Input> m_inputs;
    std::optional<Error> m_error;
    bool m_committed = false;
};

/// Removes every temporary of every live AtomicFileSet. Async-signal-safe: the tools call it
/// from their SIGINT/SIGTERM/SIGHUP handler.
void removeOutputTemporaries() noexcept;

/// The bytes of a PNG of interleaved 8- or 16-bit (native-endian) pixels with 1..4 channels,
/// row 0 on top, stored as given (no colour conversion, alpha not premultiplied), written by
/// OpenImageIO through the probe_oiio plugin. Errors: NotBuilt (plugin not found),
/// InvalidArgument (sizes, channels, bits), OutputFailed.
Result<std::vector<uint8_t>> encodePng(int width, int height, int channels, int bits, const void* pixels);

/// Writes an EXR to an explicit path (no rename); used with AtomicFileSet.
/// Errors: ErrorCode::OutputFailed; ErrorCode::InvalidArgument for an inconsistent ExrImage
/// (plane sizes that do not match width x height, empty or duplicate channel names) — also for
/// writeExrAtomic.
Status writeExr(const std::string& path, const ExrImage& image);

}  // namespace probe
