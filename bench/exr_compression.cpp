// SPDX-License-Identifier: Apache-2.0
// exr_compression: what each OpenEXR compression costs on shadow maps (docs/shadowbake.md#compression).
// Reads the float channel Z of each FILE, writes it with every compression Debian's OpenEXR 3.1
// has, with 1 and with THREADS threads (OpenEXR's global pool, OutputFile(numThreads)), REPEATS
// times each, reads it back and compares the bits. One line per file, compression and thread
// count: file size, ratio to uncompressed, min wall ms and min process CPU ms of the write, min
// wall ms of the read, and the largest |difference| after the round trip (0 = bit-exact).
// "zip/1" is zip at zlib level 1 (OpenEXR's default level is 4), for comparison.
//   exr_compression [--threads N (2)] [--repeats R (5)] [--tmp DIR (/tmp)] FILE.exr...
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <exception>
#include <string>
#include <vector>

#include <sys/stat.h>
#include <unistd.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfThreading.h>

namespace {

struct Plane {
    int w = 0, h = 0;
    std::vector<float> z;
};

Plane readZ(const char* path, int threads) {
    Imf::InputFile file(path, threads);
    const Imath::Box2i dw = file.header().dataWindow();
    Plane p;
    p.w = dw.max.x - dw.min.x + 1;
    p.h = dw.max.y - dw.min.y + 1;
    p.z.assign(size_t(p.w) * p.h, 0.0f);
    char* base =
        reinterpret_cast<char*>(p.z.data()) - (ptrdiff_t(dw.min.y) * p.w + dw.min.x) * ptrdiff_t(sizeof(float));
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, base, sizeof(float), size_t(p.w) * sizeof(float)));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return p;
}

void writeZ(const std::string& path, const Plane& p, Imf::Compression c, int level, int threads) {
    Imf::Header header(p.w, p.h);
    header.compression() = c;
    if (level >= 0) header.zipCompressionLevel() = level;
    header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
    Imf::FrameBuffer fb;
    fb.insert("Z", Imf::Slice(Imf::FLOAT, (char*)p.z.data(), sizeof(float), size_t(p.w) * sizeof(float)));
    Imf::OutputFile file(path.c_str(), header, threads);
    file.setFrameBuffer(fb);
    file.writePixels(p.h);
}

double cpuMs() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

double wallMs() {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Largest |a - b| over the plane; +inf texels must stay +inf (a mismatch counts as inf).
double maxDiff(const Plane& a, const Plane& b) {
    double d = 0.0;
    for (size_t i = 0; i < a.z.size(); ++i) {
        if (std::memcmp(&a.z[i], &b.z[i], sizeof(float)) == 0) continue;
        const double e = std::fabs(double(a.z[i]) - double(b.z[i]));
        d = std::max(d, std::isnan(e) ? INFINITY : e);
    }
    return d;
}

struct Codec {
    const char* name;
    Imf::Compression c;
    int zip_level = -1;  ///< -1: OpenEXR's default
};

const Codec kCodecs[] = {
    {"none", Imf::NO_COMPRESSION},     {"rle", Imf::RLE_COMPRESSION},      {"zips", Imf::ZIPS_COMPRESSION},
    {"zip", Imf::ZIP_COMPRESSION},     {"zip/1", Imf::ZIP_COMPRESSION, 1}, {"piz", Imf::PIZ_COMPRESSION},
    {"pxr24", Imf::PXR24_COMPRESSION}, {"b44", Imf::B44_COMPRESSION},      {"b44a", Imf::B44A_COMPRESSION},
    {"dwaa", Imf::DWAA_COMPRESSION},   {"dwab", Imf::DWAB_COMPRESSION}};

}  // namespace

int main(int argc, char** argv) {
    int threads = 2, repeats = 5;
    std::string tmp = "/tmp";
    std::vector<const char*> files;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
            threads = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
            repeats = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--tmp") && i + 1 < argc)
            tmp = argv[++i];
        else
            files.push_back(argv[i]);
    }
    if (files.empty()) {
        std::fprintf(stderr, "usage: exr_compression [--threads N] [--repeats R] [--tmp DIR] FILE.exr...\n");
        return 1;
    }
    const std::string out = tmp + "/exr_compression_" + std::to_string(getpid()) + ".exr";
    std::printf("%-34s %-6s %3s %10s %6s %9s %9s %9s %10s\n", "file", "codec", "thr", "bytes", "ratio", "write_ms",
                "cpu_ms", "read_ms", "max_diff");
    try {
        for (const char* f : files) {
            Imf::setGlobalThreadCount(threads);
            const Plane src = readZ(f, threads);
            const double raw = double(src.z.size()) * sizeof(float);
            std::string label = f;
            label = label.substr(label.find_last_of('/') + 1);
            for (const Codec& codec : kCodecs) {
                for (int t : {1, threads}) {
                    Imf::setGlobalThreadCount(t);
                    double best_wall = 1e300, best_cpu = 1e300, best_read = 1e300;
                    Plane back;
                    for (int r = 0; r < repeats; ++r) {
                        const double w0 = wallMs(), c0 = cpuMs();
                        writeZ(out, src, codec.c, codec.zip_level, t);
                        best_wall = std::min(best_wall, wallMs() - w0);
                        best_cpu = std::min(best_cpu, cpuMs() - c0);
                        const double r0 = wallMs();
                        back = readZ(out.c_str(), t);
                        best_read = std::min(best_read, wallMs() - r0);
                    }
                    struct stat st {};
                    stat(out.c_str(), &st);
                    std::printf("%-34s %-6s %3d %10lld %6.3f %9.1f %9.1f %9.1f %10.3g\n", label.c_str(), codec.name, t,
                                (long long)st.st_size, double(st.st_size) / raw, best_wall, best_cpu, best_read,
                                maxDiff(src, back));
                    if (t == threads) break;
                }
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "exr_compression: %s\n", e.what());
        unlink(out.c_str());
        return 2;
    }
    unlink(out.c_str());
    return 0;
}
