// SPDX-License-Identifier: Apache-2.0
// Private: the EXR side of image_io. The OpenEXR code itself is in the probe_exr plugin
// (exr_plugin.{h,cpp}), loaded on the first EXR read or write.
#pragma once

#include <memory>
#include <string>

#include <probe/image_io.h>

namespace probe::detail {

/// The 4-byte OpenEXR magic number (76 2f 31 01).
constexpr unsigned char kExrMagic[4] = {0x76, 0x2f, 0x31, 0x01};

/// Opens an EXR for streaming (scanline or tiled, single or multi-part, any compression).
/// The header is validated before anything is allocated.
/// Errors: InputUnreadable (corrupt/truncated), InputInvalid (dimensions, max_pixels,
/// no RGB/Y channels), Unsupported (deep data), InvalidArgument (unknown --channels),
/// NotBuilt (the probe_exr plugin cannot be loaded).
Result<std::unique_ptr<ImageReader>> openExrReader(const std::string& path, const ReadOptions& opt);

/// A fresh `<target>.<random>.tmp` path in the target's directory (the file is not created).
std::string temporaryPathFor(const std::string& target);

}  // namespace probe::detail
