// SPDX-License-Identifier: Apache-2.0
// Private: libprobe's own streaming reader for Radiance .hdr (RGBE/XYZE) and PFM, the one
// hand-written codec of the project (docs/conventions.md#input-errors-exit-codes-and-limits). Fuzzed (fuzz/).
#pragma once

#include <memory>
#include <string>

#include <probe/image_io.h>

namespace probe::detail {

/// Opens a Radiance .hdr / .pic file (magic "#?RADIANCE" or "#?RGBE").
/// Errors: InputUnreadable (truncated, corrupt), InputInvalid (dimensions, max_pixels),
/// Unsupported (an unknown FORMAT=).
Result<std::unique_ptr<ImageReader>> openHdrReader(const std::string& path, const ReadOptions& opt);

/// Opens a PFM file (magic "PF" colour or "Pf" grey).
/// Errors: as openHdrReader.
Result<std::unique_ptr<ImageReader>> openPfmReader(const std::string& path, const ReadOptions& opt);

}  // namespace probe::detail
