// SPDX-License-Identifier: Apache-2.0
// The .hdr / PFM decode floor of the shproject benchmark (docs/performance.md): a process that
// only decodes a file with libprobe's streaming reader (the one shproject uses), in 64-row
// chunks, and nothing else — it maps neither OpenEXR nor OpenColorIO.
//   decode_floor_hdr FILE.hdr|FILE.pfm [--chunk ROWS (64)]
// Prints the sum of a sample of the pixels (so the decode cannot be optimised away).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "image/hdr_reader.h"

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: decode_floor_hdr FILE [--chunk ROWS]\n");
        return 1;
    }
    int chunk = 64;
    if (argc >= 4 && !std::strcmp(argv[2], "--chunk")) chunk = std::max(1, std::atoi(argv[3]));
    const std::string path = argv[1];
    const bool pfm = path.size() > 4 && path.compare(path.size() - 4, 4, ".pfm") == 0;
    auto rd = pfm ? probe::detail::openPfmReader(path, {}) : probe::detail::openHdrReader(path, {});
    if (!rd) {
        std::fprintf(stderr, "decode_floor_hdr: %s: %s\n", path.c_str(), rd.error().message.c_str());
        return 2;
    }
    const int w = (*rd)->info().width, h = (*rd)->info().height;
    std::vector<float> buf(size_t(w) * chunk * 3);
    double sum = 0.0;
    for (int y = 0; y < h; y += chunk) {
        const int count = std::min(chunk, h - y);
        if (probe::Status st = (*rd)->readRows(y, count, buf.data()); !st) {
            std::fprintf(stderr, "decode_floor_hdr: %s: %s\n", path.c_str(), st.error().message.c_str());
            return 2;
        }
        for (size_t k = 0; k < size_t(w) * count * 3; k += 997) sum += buf[k];
    }
    std::printf("%d x %d, sample sum %.6g\n", w, h, sum);
    return 0;
}
