// SPDX-License-Identifier: Apache-2.0
// The EXR decode floor of the shproject benchmark (docs/performance.md): a process that only
// decodes a file with OpenEXR, as fast as the library allows, and nothing else — no libprobe,
// no OpenColorIO. R, G, B are read as float into an interleaved buffer (what shproject
// consumes) with OpenEXR's global thread pool.
//   decode_floor_exr FILE.exr [--threads N (2)] [--chunk ROWS (64; 0 = the whole image at once)]
// Prints the sum of the pixels (so the decode cannot be optimised away).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfThreading.h>

int main(int argc, char** argv) {
    if (argc < 2) {
        std::fprintf(stderr, "usage: decode_floor_exr FILE.exr [--threads N] [--chunk ROWS]\n");
        return 1;
    }
    int threads = 2, chunk = 64;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!std::strcmp(argv[i], "--threads"))
            threads = std::atoi(argv[i + 1]);
        else if (!std::strcmp(argv[i], "--chunk"))
            chunk = std::atoi(argv[i + 1]);
    }
    try {
        Imf::setGlobalThreadCount(threads);
        Imf::InputFile file(argv[1], threads);
        const Imath::Box2i dw = file.header().dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        if (chunk <= 0 || chunk > h) chunk = h;
        std::vector<float> buf(size_t(w) * chunk * 3);
        double sum = 0.0;
        for (int y = dw.min.y; y <= dw.max.y; y += chunk) {
            const int count = std::min(chunk, dw.max.y - y + 1);
            // Slices whose base points so that (dw.min.x, y) lands on buf[0].
            char* base =
                reinterpret_cast<char*>(buf.data()) - (ptrdiff_t(y) * w + dw.min.x) * ptrdiff_t(3 * sizeof(float));
            Imf::FrameBuffer fb;
            const char* names[3] = {"R", "G", "B"};
            for (int c = 0; c < 3; ++c)
                fb.insert(names[c], Imf::Slice(Imf::FLOAT, base + c * sizeof(float), 3 * sizeof(float),
                                               size_t(w) * 3 * sizeof(float)));
            file.setFrameBuffer(fb);
            file.readPixels(y, y + count - 1);
            for (size_t k = 0; k < size_t(w) * count * 3; k += 997) sum += buf[k];
        }
        std::printf("%d x %d, sample sum %.6g\n", w, h, sum);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "decode_floor_exr: %s: %s\n", argv[1], e.what());
        return 2;
    }
    return 0;
}
