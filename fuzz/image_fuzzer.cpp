// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over probe::openImage for the formats libprobe decodes itself or through
// OpenEXR: Radiance .hdr, PFM and EXR. The bytes go to an anonymous memfd and are opened by its
// /proc/self/fd path, so the real file-based entry point is what gets fuzzed.
// Other inputs are skipped (they would go to the OpenImageIO plugin, which is not ours to fuzz).
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <sys/mman.h>
#include <unistd.h>

#include <probe/image_io.h>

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
    if (!ownFormat(data, size)) return 0;
    const int fd = ::memfd_create("probe_fuzz", MFD_CLOEXEC);
    if (fd < 0) return 0;
    size_t done = 0;
    while (done < size) {
        const ssize_t k = ::write(fd, data + done, size - done);
        if (k <= 0) break;
        done += size_t(k);
    }
    const std::string path = "/proc/self/fd/" + std::to_string(fd);
    probe::ReadOptions opt;
    opt.max_pixels = 1 << 22;  // 16M pixels: keeps libFuzzer's default 2 GB RSS limit meaningful
    opt.threads = 1;
    auto reader = probe::openImage(path, opt);
    if (reader) {
        const probe::ImageInfo& info = (*reader)->info();
        const int chunk = 16;
        std::vector<float> rows(size_t(info.width) * chunk * 3);
        for (int y = 0; y < info.height; y += chunk) {
            const int n = info.height - y < chunk ? info.height - y : chunk;
            if (!(*reader)->readRows(y, n, rows.data())) break;
        }
    }
    ::close(fd);
    return 0;
}
