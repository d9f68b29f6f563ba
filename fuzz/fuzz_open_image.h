// SPDX-License-Identifier: Apache-2.0
// Shared by the image and EXR fuzz targets: the bytes (after an optional prefix) go to an
// anonymous memfd, opened by its /proc/self/fd path through probe::openImage, so the real
// file-based entry point is fuzzed; every row is then decoded.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>

#include <probe/image_io.h>

namespace probe::fuzz {

inline bool writeAll(int fd, const uint8_t* d, size_t n) {
    while (n > 0) {
        const ssize_t k = ::write(fd, d, n);
        if (k <= 0) return false;
        d += k;
        n -= size_t(k);
    }
    return true;
}

inline void openAndDecode(const uint8_t* prefix, size_t prefix_size, const uint8_t* data, size_t size) {
    const int fd = ::memfd_create("probe_fuzz", MFD_CLOEXEC);
    if (fd < 0) return;
    if (writeAll(fd, prefix, prefix_size) && writeAll(fd, data, size)) {
        ReadOptions opt;
        opt.max_pixels = 1 << 22;  // 16M pixels: keeps libFuzzer's default 2 GB RSS limit meaningful
        opt.threads = 1;
        auto reader = openImage("/proc/self/fd/" + std::to_string(fd), opt);
        if (reader) {
            const ImageInfo& info = (*reader)->info();
            const int chunk = 16;
            std::vector<float> rows(size_t(info.width) * chunk * 3);
            for (int y = 0; y < info.height; y += chunk) {
                const int n = info.height - y < chunk ? info.height - y : chunk;
                if (!(*reader)->readRows(y, n, rows.data())) break;
            }
        }
    }
    ::close(fd);
}

}  // namespace probe::fuzz
