// SPDX-License-Identifier: Apache-2.0
// A program linking the installed libprobe (tests/consumer/CMakeLists.txt): prints the SH basis
// value Y00 and the triangle and light counts of a glTF scene, so that the test can check both
// the headers and the link (tinygltf) of the exported probe::probe.
#include <cstdio>

#include <probe/gltf_scene.h>
#include <probe/sh.h>

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: probe_consumer_lib SCENE.gltf\n");
        return 1;
    }
    double y[9];
    probe::shBasisOrder2(glm::dvec3(0.0, 1.0, 0.0), y);
    auto scene = probe::loadGltfScene(argv[1]);
    if (!scene) {
        std::fprintf(stderr, "probe_consumer_lib: %s\n", scene.error().message.c_str());
        return 2;
    }
    std::printf("Y00 %.9f triangles %zu lights %zu\n", y[0], scene->triangles.size(), scene->lights.size());
    return 0;
}
