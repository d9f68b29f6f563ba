// SPDX-License-Identifier: Apache-2.0
// Private: the OpenImageIO plugin `probe_oiio` and its loader. The plugin is a MODULE linking
// OpenImageIO; libprobe dlopen()s it on first use, so that a process reading only
// EXR/.hdr/.pfm never maps libOpenImageIO (≈0.37 s and ≈134 MB at start-up, NOTES-deps.md).
// The seam is a tiny C ABI (below): no C++ or OIIO types cross it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <probe/image_io.h>

extern "C" {

/// Bumped whenever a signature or ProbeOiioInfo changes; the loader refuses other versions.
#define PROBE_OIIO_ABI_VERSION 2

/// What the plugin learnt from the file's header.
struct ProbeOiioInfo {
    int width;
    int height;
    int file_channels;
    int ldr;                 ///< 1 for integer-coded (display-referred) files
    int dds_cubemap;         ///< 1 for a DDS cube map (6 faces stacked +x -x +y -y +z -z)
    char format[32];         ///< OIIO format name ("png", "dds", ...)
    char textureformat[64];  ///< OIIO "textureformat" attribute ("" if absent)
};

typedef int (*ProbeOiioAbiVersionFn)(void);
/// Opens `path`; returns a handle or NULL with a one-line message in err[err_size].
typedef void* (*ProbeOiioOpenFn)(const char* path, struct ProbeOiioInfo* info, char* err, size_t err_size);
/// Reads rows [y0, y0 + count) as float RGB (width * count * 3 floats); 0 on success.
typedef int (*ProbeOiioReadRowsFn)(void* handle, int y0, int count, float* out, char* err, size_t err_size);
typedef void (*ProbeOiioCloseFn)(void* handle);
/// Encodes interleaved 8- or 16-bit (`bits`, native-endian) pixels of 1..4 channels, row 0 on
/// top, as a PNG in memory. Returns a malloc()ed buffer of *size bytes (the caller free()s it)
/// or NULL with a one-line message in err[err_size].
typedef void* (*ProbeOiioEncodePngFn)(int width, int height, int channels, int bits, const void* pixels, size_t* size,
                                      char* err, size_t err_size);
}

namespace probe::detail {

/// The plugin's file name ("probe_oiio.so").
constexpr const char* kOiioPluginName = "probe_oiio.so";

/// Where the loader looks, in order: each entry of $PROBE_PLUGIN_PATH (':'-separated files
/// or directories), then the places of plugin_loader.h (pluginCandidates).
std::vector<std::string> oiioPluginCandidates();

/// True once the plugin has been loaded into this process.
bool oiioPluginLoaded();

/// Opens any image OpenImageIO can read, through the plugin.
/// Errors: NotBuilt (plugin not found or not loadable), InputUnreadable (OIIO cannot read it),
/// InputInvalid (dimensions, max_pixels).
Result<std::unique_ptr<ImageReader>> openOiioReader(const std::string& path, const ReadOptions& opt);

/// encodePng() (image_io.h) through the plugin. Errors: NotBuilt (plugin not found),
/// OutputFailed (OIIO refused), InvalidArgument (sizes, channels, bits).
Result<std::vector<uint8_t>> encodeOiioPng(int width, int height, int channels, int bits, const void* pixels);

}  // namespace probe::detail
