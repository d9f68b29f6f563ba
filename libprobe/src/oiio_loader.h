// SPDX-License-Identifier: Apache-2.0
// Private: the loader of the OpenImageIO plugin `probe_oiio` (dlopen()ed on first use, so that
// a process reading only EXR/.hdr/.pfm never maps libOpenImageIO).
#pragma once

#include <memory>
#include <string>

#include <probe/image_io.h>

namespace probe::detail {

/// Opens any image OpenImageIO can read, through the plugin.
/// Errors: NotBuilt (plugin not found or not loadable), InputUnreadable (OIIO cannot read it),
/// InputInvalid (dimensions, max_pixels).
Result<std::unique_ptr<ImageReader>> openOiioReader(const std::string& path, const ReadOptions& opt);

}  // namespace probe::detail
