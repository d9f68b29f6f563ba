// SPDX-License-Identifier: Apache-2.0
// Irradiance benchmarks (docs/performance.md, "irradiance"):
//   BM_IrradianceShEndToEnd   4096x2048 EXR -> read -> projectSh (order 2) -> 1024x512 SH map -> EXR
//   BM_IrradianceExact        exact method from a 1024x512 map to 128x64 / 256x128, 1 and 2 threads
//   BM_IrradianceExactPrefilter  the same with --prefilter 4 (bright texels kept)
//   BM_ExactTree / BM_ExactFullSum  the exact sum over prebuilt samples, hierarchical
//                             (exactIrradiance, tree build included) and dense (exactIrradianceFullSum),
//                             2048x1024 -> 6 x 128^2 faces and 8192x4096 -> 128x64; run them with
//                             --benchmark_enable_random_interleaving=true to take turns
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <probe/image_io.h>
#include <probe/irradiance.h>
#include <probe/sh.h>

namespace {

using namespace probe;

// A deterministic sky with a sun (not band-limited), W x W/2 gltf lat-long.
std::vector<float> skyMap(int w) {
    const int h = w / 2;
    std::vector<float> rgb(size_t(w) * h * 3);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const double t = std::numbers::pi * (j + 0.5) / h, p = 2 * std::numbers::pi * ((i + 0.5) / w - 0.5);
            const double sun = std::exp(-((t - 0.6) * (t - 0.6) + (p - 0.8) * (p - 0.8)) * 400.0);
            float* q = &rgb[(size_t(j) * w + i) * 3];
            q[0] = float(0.5 + 0.4 * std::cos(t) + 2000.0 * sun);
            q[1] = float(0.6 + 0.3 * std::cos(t) * std::sin(p) + 1800.0 * sun);
            q[2] = float(0.9 + 0.2 * std::sin(t) + 1000.0 * sun);
        }
    return rgb;
}

const std::string& bigExr() {
    static std::string path = [] {
        std::string p = (std::filesystem::temp_directory_path() / "probe_irradiance_bench_4096.exr").string();
        if (!std::filesystem::exists(p)) {
            std::vector<float> rgb = skyMap(4096);
            ExrImage img;
            img.width = 4096;
            img.height = 2048;
            img.channel_names = {"R", "G", "B"};
            img.data.assign(3, std::vector<float>(size_t(4096) * 2048));
            for (size_t k = 0; k < size_t(4096) * 2048; ++k)
                for (int c = 0; c < 3; ++c) img.data[c][k] = rgb[k * 3 + c];
            if (!writeExrAtomic(p, img)) std::fprintf(stderr, "cannot write %s\n", p.c_str());
        }
        return p;
    }();
    return path;
}

void BM_IrradianceShEndToEnd(benchmark::State& state) {
    const std::string& in = bigExr();
    const std::string out = (std::filesystem::temp_directory_path() / "probe_irradiance_bench_out.exr").string();
    ExecOptions exec;
    exec.threads = int(state.range(0));
    for (auto _ : state) {
        ReadOptions ro;
        ro.threads = exec.threads;
        Result<Image> img = readImage(in, ro);
        if (!img) {
            state.SkipWithError(img.error().message.c_str());
            return;
        }
        ProjectOptions po;
        po.exec = exec;
        EnvLayout lay{Layout::LatLong, LatLongConvention::Gltf, img->width, img->height};
        Result<ShCoeffs> l = projectSh(lay, img->rgb.data(), po);
        Result<IrradianceMap> m = shIrradianceMap(*l, EnvLayout{Layout::LatLong, LatLongConvention::Gltf, 1024, 512},
                                                  IrradianceNormalization::E, exec);
        ExrImage x;
        x.width = 1024;
        x.height = 512;
        x.channel_names = {"R", "G", "B"};
        x.data.assign(3, std::vector<float>(size_t(1024) * 512));
        for (size_t k = 0; k < size_t(1024) * 512; ++k)
            for (int c = 0; c < 3; ++c) x.data[c][k] = m->rgb[k * 3 + c];
        benchmark::DoNotOptimize(writeExrAtomic(out, x).ok());
    }
}
BENCHMARK(BM_IrradianceShEndToEnd)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void exactBench(benchmark::State& state, int prefilter) {
    static const std::vector<float> rgb = skyMap(1024);
    const EnvLayout in{Layout::LatLong, LatLongConvention::Gltf, 1024, 512};
    const int ow = int(state.range(0));
    const EnvLayout out{Layout::LatLong, LatLongConvention::Gltf, ow, ow / 2};
    ExecOptions exec;
    exec.threads = int(state.range(1));
    ExactOptions xo;
    xo.prefilter = prefilter;
    for (auto _ : state) {
        Result<IrradianceMap> m = exactIrradianceMap(in, rgb.data(), out, IrradianceNormalization::E, xo, exec);
        benchmark::DoNotOptimize(m->rgb.data());
    }
    state.counters["pairs/s"] =
        benchmark::Counter(double(in.width) * in.height * out.width * out.height / prefilter / prefilter,
                           benchmark::Counter::kIsIterationInvariantRate);
}
void BM_IrradianceExact(benchmark::State& state) { exactBench(state, 1); }
void BM_IrradianceExactPrefilter4(benchmark::State& state) { exactBench(state, 4); }
BENCHMARK(BM_IrradianceExact)
    ->Args({128, 1})
    ->Args({128, 2})
    ->Args({256, 1})
    ->Args({256, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_IrradianceExactPrefilter4)->Args({256, 2})->Unit(benchmark::kMillisecond)->UseRealTime();

// Samples of the sky at W x W/2 and the normals of the output (kept between benchmarks).
struct ExactCase {
    CosineSamples samples;
    std::vector<glm::dvec3> normals;
};

const ExactCase& exactCase(int in_w, bool faces) {
    static std::map<std::pair<int, bool>, ExactCase> cases;
    auto it = cases.find({in_w, faces});
    if (it != cases.end()) return it->second;
    ExactCase& c = cases[{in_w, faces}];
    const std::vector<float> rgb = skyMap(in_w);
    c.samples = *cosineSamples(EnvLayout{Layout::LatLong, LatLongConvention::Gltf, in_w, in_w / 2}, rgb.data());
    std::vector<double> omega;
    layoutDirections(faces ? EnvLayout{Layout::Faces, LatLongConvention::Gltf, 128, 128}
                           : EnvLayout{Layout::LatLong, LatLongConvention::Gltf, 128, 64},
                     c.normals, omega);
    return c;
}

void exactPathBench(benchmark::State& state, bool tree) {
    const bool faces = state.range(0) == 2048;
    const ExactCase& c = exactCase(int(state.range(0)), faces);
    ExecOptions exec;
    exec.threads = int(state.range(1));
    for (auto _ : state) {
        std::vector<glm::dvec3> e =
            tree ? exactIrradiance(c.samples, c.normals, exec) : exactIrradianceFullSum(c.samples, c.normals, exec);
        benchmark::DoNotOptimize(e.data());
    }
    state.SetLabel(faces ? "2048x1024 -> 6x128^2" : "8192x4096 -> 128x64");
}
void BM_ExactTree(benchmark::State& state) { exactPathBench(state, true); }
void BM_ExactFullSum(benchmark::State& state) { exactPathBench(state, false); }
BENCHMARK(BM_ExactTree)
    ->Args({2048, 2})
    ->Args({8192, 2})
    ->Args({2048, 1})
    ->Args({8192, 1})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_ExactFullSum)
    ->Args({2048, 2})
    ->Args({8192, 2})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
