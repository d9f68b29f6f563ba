// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over the EXR path of probe::openImage: the header walk that bounds what
// OpenEXR may allocate (docs/reliability.md#limits), then OpenEXR's header and chunk decoding
// through the probe_exr plugin. Inputs that do not start with the EXR magic get it prepended, so
// every execution reaches the EXR reader. The bytes go to a memfd opened by its /proc/self/fd
// path: the real file-based entry point is fuzzed.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "fuzz_open_image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const uint8_t kExr[4] = {0x76, 0x2f, 0x31, 0x01};
    const bool has_magic = size >= 4 && std::memcmp(data, kExr, 4) == 0;
    probe::fuzz::openAndDecode(kExr, has_magic ? 0 : 4, data, size);
    return 0;
}
