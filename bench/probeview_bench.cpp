// SPDX-License-Identifier: Apache-2.0
// probeview render times (docs/performance.md): the sample scene at 1280x720 (SH + one shadowed
// light), a sheet, and the GL light-depth pass against libprobe's CPU rasteriser on the same
// scene and map size. Wall-clock times (llvmpipe renders on its own threads; reads back with
// glFinish), shader compilation excluded by a warm-up.
//   [PROBE_BENCH_SCENE=SCENE.gltf] LP_NUM_THREADS=2 build/bench/probeview_bench [--benchmark_min_time=1]
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include <benchmark/benchmark.h>

#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>
#include <probe/shadow_raster.h>

#include "osmesa_context.h"
#include "scene_render.h"
#include "shadow_set.h"
#include "sphere_render.h"

namespace {

using namespace probe;
using namespace probe::view;

std::string samplePath(const std::string& f) { return std::string(PROBE_TEST_DATA_DIR) + "/" + f; }

OsMesaContext* context() {
    static auto ctx = OsMesaContext::create();
    return ctx ? ctx->get() : nullptr;
}

ShLighting sky() {
    ShLighting sh;
    for (int c = 0; c < 3; ++c) sh.m[size_t(c)][3][3] = 3.0;
    return sh;
}

struct Fixture {
    Scene scene;
    std::vector<MapPlan> plans;
    std::vector<SceneLight> lights;
};

Fixture load(const std::string& gltf, const std::string& path_scene, int size, std::optional<SceneLight> cli = {}) {
    Fixture f;
    auto s = loadGltfScene(path_scene.empty() ? samplePath(gltf) : path_scene);
    if (!s) std::abort();
    f.scene = std::move(*s);
    BakeOptions bo;
    bo.size = size;
    bo.cli_light = cli;
    f.lights = *selectLights(f.scene, bo);
    f.plans = *planShadowMaps(f.scene, f.lights, bo);
    return f;
}

void BM_ViewSampleScene1280x720(benchmark::State& state) {
    if (!context()) return state.SkipWithError("no OSMesa context");
    Fixture f = load("ground_box_sun.gltf", "", 2048);
    Scene light_only;
    light_only.lights = f.lights;
    ShadeLight l = sceneLights(light_only)[0];
    ShadowMapInfo m = shadowMapInfoFromPlan(f.plans[0]);
    m.z = *rasterizeDepth(f.scene, f.plans[0].raster);
    l.maps.push_back(m);
    ViewOptions vo;
    vo.filter = state.range(0) == 0 ? ShadowFilter::Hard : ShadowFilter::Pcf5;
    auto cam = *chooseCamera(f.scene, "auto", vo.width, vo.height);
    std::vector<glm::dvec3> base(f.scene.materials.size(), glm::dvec3(0.8));
    (void)renderView(f.scene, base, sky(), {l}, cam, vo);  // warm-up: shader compilation
    for (auto _ : state) benchmark::DoNotOptimize(renderView(f.scene, base, sky(), {l}, cam, vo));
    state.SetLabel(state.range(0) == 0 ? "hard" : "pcf5");
}
BENCHMARK(BM_ViewSampleScene1280x720)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_SheetSphere256(benchmark::State& state) {
    if (!context()) return state.SkipWithError("no OSMesa context");
    (void)renderIrradianceSphere(sky(), 256);
    for (auto _ : state) benchmark::DoNotOptimize(renderIrradianceSphere(sky(), 256));
}
BENCHMARK(BM_SheetSphere256)->Unit(benchmark::kMillisecond)->UseRealTime();

// Light-depth: GL (llvmpipe) vs libprobe's CPU rasteriser (2 threads), same plan, on
// 2CylinderEngine or on the scene $PROBE_BENCH_SCENE names (bench/dense_scene).
Fixture& engine(int size) {
    static std::map<int, Fixture> cache;
    auto it = cache.find(size);
    if (it != cache.end()) return it->second;
    const char* env = std::getenv("PROBE_BENCH_SCENE");
    std::string p = env && *env
                        ? std::string(env)
                        : std::string(PROBE_SHARED_DATA_DIR) + "/gltf/2CylinderEngine/glTF-Binary/2CylinderEngine.glb";
    return cache[size] = load("", p, size, commandLineLight(LightKind::Directional, {0, 0, 0}, {-0.3, -0.8, -0.5}));
}

void BM_LightDepthGl(benchmark::State& state) {
    if (!context()) return state.SkipWithError("no OSMesa context");
    Fixture& f = engine(int(state.range(0)));
    ShadowMapInfo m = shadowMapInfoFromPlan(f.plans[0]);
    (void)renderLightDepth(f.scene, m);
    for (auto _ : state) benchmark::DoNotOptimize(renderLightDepth(f.scene, m));
    state.SetLabel(std::to_string(f.scene.triangles.size()) + " triangles");
}
BENCHMARK(BM_LightDepthGl)->Arg(2048)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_LightDepthCpu(benchmark::State& state) {
    Fixture& f = engine(int(state.range(0)));
    ExecOptions exec;
    exec.threads = 2;
    for (auto _ : state) benchmark::DoNotOptimize(rasterizeDepth(f.scene, f.plans[0].raster, exec));
    state.SetLabel(std::to_string(f.scene.triangles.size()) + " triangles");
}
BENCHMARK(BM_LightDepthCpu)->Arg(2048)->Arg(4096)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
