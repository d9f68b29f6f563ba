// SPDX-License-Identifier: Apache-2.0
#include "hdr_reader.h"

namespace probe::detail {

Result<std::unique_ptr<ImageReader>> openHdrReader(const std::string& path, const ReadOptions&) {
    return makeError(ErrorCode::NotBuilt, "Radiance .hdr reading is not implemented yet", path);
}

Result<std::unique_ptr<ImageReader>> openPfmReader(const std::string& path, const ReadOptions&) {
    return makeError(ErrorCode::NotBuilt, "PFM reading is not implemented yet", path);
}

}  // namespace probe::detail
