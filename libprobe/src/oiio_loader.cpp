// SPDX-License-Identifier: Apache-2.0
#include "oiio_loader.h"

namespace probe::detail {

Result<std::unique_ptr<ImageReader>> openOiioReader(const std::string& path, const ReadOptions&) {
    return makeError(ErrorCode::InputUnreadable,
                     "not an EXR, Radiance HDR or PFM file, and no other reader recognises it", path);
}

}  // namespace probe::detail
