// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over probe::openImage for the formats libprobe decodes itself or through
// OpenEXR: Radiance .hdr, PFM and EXR. The bytes go to an anonymous memfd and are opened by its
// /proc/self/fd path, so the real file-based entry point is what gets fuzzed.
// Other inputs are skipped (they would go to the OpenImageIO plugin, which is not ours to fuzz).
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_open_image.h"

namespace {

bool ownFormat(const uint8_t* d, size_t n) {
    static const uint8_t kExr[4] = {0x76, 0x2f, 0x31, 0x01};
    if (n >= 4 && std::memcmp(d, kExr, 4) == 0) return true;
    if (n >= 6 && std::memcmp(d, "#?RGBE", 6) == 0) return true;
    if (n >= 10 && std::memcmp(d, "#?RADIANCE", 10) == 0) return true;
    // Exactly openImage's PFM test ("PF"/"Pf" then whitespace); anything else would load the
    // OpenImageIO plugin.
    return n >= 3 && d[0] == 'P' && (d[1] == 'F' || d[1] == 'f') &&
           (d[2] == '\n' || d[2] == '\r' || d[2] == ' ' || d[2] == '\t');
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (ownFormat(data, size)) probe::fuzz::openAndDecode(nullptr, 0, data, size);
    return 0;
}
