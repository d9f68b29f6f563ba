// SPDX-License-Identifier: Apache-2.0
// SH projection throughput (in memory, by layout size and thread count) and the decode floor
// (EXR through OpenEXR, .hdr through libprobe's reader) of the files made by
// `probe_make_samples --bench DIR`. Run: sh_bench DIR [benchmark flags].
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <probe/image_io.h>
#include <probe/sh.h>

namespace {

std::string g_dir = "/tmp/bench";

void BM_ProjectLatLong(benchmark::State& state) {
    const int w = int(state.range(0)), h = w / 2, threads = int(state.range(1)), order = int(state.range(2));
    std::vector<float> img(size_t(w) * h * 3);
    for (size_t k = 0; k < img.size(); ++k) img[k] = float(k % 97) * 0.01f;
    probe::EnvLayout env{probe::Layout::LatLong, probe::LatLongConvention::Gltf, w, h};
    probe::ProjectOptions opt;
    opt.order = order;
    opt.exec.threads = threads;
    for (auto _ : state) {
        auto r = probe::projectSh(env, img.data(), opt);
        benchmark::DoNotOptimize(r.ok());
    }
    state.counters["Mpixel/s"] =
        benchmark::Counter(double(w) * h * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProjectLatLong)
    ->ArgsProduct({{1024, 4096, 8192}, {1, 2}, {2}})
    ->Args({4096, 2, 8})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_ProjectCross(benchmark::State& state) {
    const int n = int(state.range(0)), threads = int(state.range(1));
    probe::EnvLayout env{probe::Layout::HCross, probe::LatLongConvention::Gltf, 4 * n, 3 * n};
    std::vector<float> img(size_t(env.width) * env.height * 3, 1.0f);
    probe::ProjectOptions opt;
    opt.exec.threads = threads;
    for (auto _ : state) benchmark::DoNotOptimize(probe::projectSh(env, img.data(), opt).ok());
    state.counters["Mpixel/s"] =
        benchmark::Counter(6.0 * n * n * state.iterations() / 1e6, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ProjectCross)->ArgsProduct({{512}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

// Decoding alone, streamed in 64-row chunks as shproject does.
void decodeFile(benchmark::State& state, const std::string& name) {
    const std::string path = g_dir + "/" + name;
    if (!std::filesystem::exists(path)) {
        state.SkipWithError(("missing " + path + " (run probe_make_samples --bench DIR)").c_str());
        return;
    }
    probe::ReadOptions ro;
    ro.threads = 2;
    for (auto _ : state) {
        auto rd = probe::openImage(path, ro);
        if (!rd) {
            state.SkipWithError(rd.error().message.c_str());
            return;
        }
        const int w = (*rd)->info().width, h = (*rd)->info().height;
        std::vector<float> buf(size_t(w) * 64 * 3);
        for (int y = 0; y < h; y += 64)
            benchmark::DoNotOptimize((*rd)->readRows(y, std::min(64, h - y), buf.data()).ok());
        state.counters["Mpixel/s"] = benchmark::Counter(double(w) * h, benchmark::Counter::kIsIterationInvariantRate);
    }
}
void BM_DecodeExr(benchmark::State& state) {
    decodeFile(state,
               "bench_sky_sun_" + std::to_string(state.range(0)) + "x" + std::to_string(state.range(0) / 2) + ".exr");
}
void BM_DecodeHdr(benchmark::State& state) {
    decodeFile(state,
               "bench_sky_sun_" + std::to_string(state.range(0)) + "x" + std::to_string(state.range(0) / 2) + ".hdr");
}
BENCHMARK(BM_DecodeExr)->Arg(1024)->Arg(4096)->Arg(8192)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DecodeHdr)->Arg(1024)->Arg(4096)->Arg(8192)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && argv[1][0] != '-') {
        g_dir = argv[1];
        for (int i = 1; i + 1 < argc; ++i) argv[i] = argv[i + 1];
        --argc;
    }
    benchmark::Initialize(&argc, argv);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
