// SPDX-License-Identifier: Apache-2.0
// shadow_bench: wall and process CPU time, triangles/second and peak RSS of one directional depth pass.
//   shadow_bench SCENE.gltf|gen1m SIZE THREADS [REPEATS]
// "gen1m" is a generated 1,000,000-triangle height field (1000 × 500 quads, two triangles
// each) over 10 m × 10 m. One process per configuration, so that ru_maxrss is that of the
// configuration. Prints one JSON line. Numbers: docs/performance.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <time.h>

#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>
#include <probe/shadow_raster.h>

static probe::Scene heightField() {
    probe::Scene s;
    s.materials.push_back({});
    const int nx = 1000, nz = 500;
    auto h = [](double x, double z) {
        return 0.3 * std::sin(1.7 * x) * std::cos(2.3 * z) + 0.1 * std::sin(7.0 * x + 3.0 * z);
    };
    auto p = [&](int i, int k) {
        double x = -5.0 + 10.0 * i / nx, z = -5.0 + 10.0 * k / nz;
        return glm::dvec3(x, h(x, z), z);
    };
    s.triangles.reserve(std::size_t(2) * nx * nz);
    for (int k = 0; k < nz; ++k)
        for (int i = 0; i < nx; ++i) {
            s.triangles.push_back({{p(i, k), p(i + 1, k), p(i + 1, k + 1)}, 0, -1});
            s.triangles.push_back({{p(i, k), p(i + 1, k + 1), p(i, k + 1)}, 0, -1});
        }
    s.bounds_min = glm::dvec3(-5, -0.4, -5);
    s.bounds_max = glm::dvec3(5, 0.4, 5);
    return s;
}

int main(int argc, char** argv) {
    if (argc < 4) {
        std::fprintf(stderr, "usage: shadow_bench SCENE|gen1m SIZE THREADS [REPEATS]\n");
        return 1;
    }
    std::string src = argv[1];
    int size = std::atoi(argv[2]), threads = std::atoi(argv[3]), repeats = argc > 4 ? std::atoi(argv[4]) : 3;
    probe::Scene scene;
    if (src == "gen1m") {
        scene = heightField();
    } else {
        auto r = probe::loadGltfScene(src);
        if (!r) {
            std::fprintf(stderr, "shadow_bench: %s: %s\n", src.c_str(), r.error().message.c_str());
            return 2;
        }
        scene = std::move(*r);
    }
    probe::BakeOptions o;
    o.size = size;
    auto plans =
        probe::planShadowMaps(scene, {probe::commandLineLight(probe::LightKind::Directional, {}, {0.3, -1.0, 0.2})}, o);
    if (!plans) return 2;
    probe::ExecOptions exec;
    exec.threads = threads;
    std::vector<double> ms, cpu;
    long long drawn = 0;
    auto process_cpu_ms = [] {
        timespec ts{};
        clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
        return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
    };
    for (int k = 0; k < repeats; ++k) {
        probe::RasterStats st;
        const double c0 = process_cpu_ms();
        auto t0 = std::chrono::steady_clock::now();
        auto z = probe::rasterizeDepth(scene, (*plans)[0].raster, exec, &st);
        auto t1 = std::chrono::steady_clock::now();
        cpu.push_back(process_cpu_ms() - c0);
        if (!z) return 2;
        drawn = st.triangles_drawn;
        ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
    }
    std::sort(ms.begin(), ms.end());
    std::sort(cpu.begin(), cpu.end());
    double med = ms[ms.size() / 2];
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    std::printf(
        "{\"scene\": \"%s\", \"triangles\": %zu, \"drawn\": %lld, \"size\": %d, \"threads\": %d, \"median_ms\": %.2f, "
        "\"min_ms\": %.2f, \"median_cpu_ms\": %.2f, \"min_cpu_ms\": %.2f, \"mtris_per_s\": %.2f, \"peak_rss_mb\": "
        "%.1f}\n",
        src == "gen1m" ? "gen1m" : src.substr(src.find_last_of('/') + 1).c_str(), scene.triangles.size(), drawn, size,
        threads, med, ms.front(), cpu[cpu.size() / 2], cpu.front(), scene.triangles.size() / med / 1000.0,
        ru.ru_maxrss / 1024.0);
    return 0;
}
