// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over the EXR path of probe::openImage: the header walk that bounds what
// OpenEXR may allocate (docs/reliability.md#limits), then OpenEXR's header and chunk decoding
// through the probe_exr plugin. Inputs that do not start with the EXR magic get it prepended, so
// every execution reaches the EXR reader. The bytes go to a memfd opened by its /proc/self/fd
// path: the real file-based entry point is fuzzed.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>

#include <probe/image_io.h>

namespace {

bool writeAll(int fd, const uint8_t* d, size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, d, n);
        if (k <= 0) return false;
        d += k;
        n -= size_t(k);
    }
    return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    static const uint8_t kExr[4] = {0x76, 0x2f, 0x31, 0x01};
    const int fd = ::memfd_create("probe_fuzz_exr", MFD_CLOEXEC);
    if (fd < 0) return 0;
    const bool has_magic = size >= 4 && std::memcmp(data, kExr, 4) == 0;
    if ((has_magic || writeAll(fd, kExr, 4)) && writeAll(fd, data, size)) {
        probe::ReadOptions opt;
        opt.max_pixels = 1 << 22;  // keeps libFuzzer's default 2 GB RSS limit meaningful
        opt.threads = 1;
        auto reader = probe::openImage("/proc/self/fd/" + std::to_string(fd), opt);
        if (reader) {
            const probe::ImageInfo& info = (*reader)->info();
            const int chunk = 16;
            std::vector<float> rows(size_t(info.width) * chunk * 3);
            for (int y = 0; y < info.height; y += chunk) {
                const int n = info.height - y < chunk ? info.height - y : chunk;
                if (!(*reader)->readRows(y, n, rows.data())) break;
            }
        }
    }
    ::close(fd);
    return 0;
}
