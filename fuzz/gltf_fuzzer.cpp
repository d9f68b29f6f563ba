// SPDX-License-Identifier: Apache-2.0
// libFuzzer target over the glTF loader through shadow planning and baking at a small size
// (docs/shadowbake.md#fuzzing). The bytes are written as the only file of a private directory,
// which the loader is confined to, so a URI can read nothing but the input itself.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <probe/gltf_scene.h>
#include <probe/shadow_bake.h>

namespace {

void removeScratchDir();

const std::string& scratchDir() {
    static const std::string dir = [] {
        char tmpl[] = "/tmp/probe_fuzz_gltf.XXXXXX";
        const char* d = ::mkdtemp(tmpl);
        if (!d) std::abort();
        return std::string(d);
    }();
    // registered after `dir` is constructed, so it runs before `dir` is destroyed
    static const bool registered = std::atexit(removeScratchDir) == 0;
    (void)registered;
    return dir;
}

void removeScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(scratchDir(), ec);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const bool glb = size >= 4 && data[0] == 'g' && data[1] == 'l' && data[2] == 'T' && data[3] == 'F';
    const std::string path = scratchDir() + (glb ? "/in.glb" : "/in.gltf");
    {
        std::ofstream f(path, std::ios::binary | std::ios::trunc);
        f.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    probe::GltfLoadOptions lo;
    lo.confine_to = scratchDir();
    lo.max_texture_pixels = 1 << 20;  // keeps libFuzzer's default 2 GB RSS limit meaningful
    auto scene = probe::loadGltfScene(path, lo);
    if (!scene) return 0;
    probe::BakeOptions bo;
    bo.size = 8;
    if (scene->lights.empty())
        bo.cli_light = probe::commandLineLight(probe::LightKind::Directional, {}, {0.3, -1, 0.2});
    probe::ExecOptions exec;
    exec.threads = 1;
    (void)probe::bakeShadows(*scene, bo, exec,
                             [](const probe::MapPlan&, const probe::ExrImage&) -> probe::Status { return {}; });
    return 0;
}
