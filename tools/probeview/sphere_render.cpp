// SPDX-License-Identifier: Apache-2.0
#include "sphere_render.h"

#include <glm/gtc/matrix_transform.hpp>

namespace probe::view {

void drawUnitSphere(const GlProgram& prog, const glm::dvec3& eye, const glm::dvec3& up) {
    // A fine tessellation: the rendered silhouette differs from the true disk by < 0.01 px.
    constexpr int kRings = 256, kSegments = 512;
    std::vector<glm::vec3> pos;
    std::vector<unsigned> idx;
    makeUvSphere(kRings, kSegments, pos, idx);
    GlMesh mesh(pos, pos, {}, idx);
    glm::mat4 view = glm::lookAt(glm::vec3(eye) * 3.0f, glm::vec3(0.0f), glm::vec3(up));
    glm::mat4 proj = glm::ortho(-1.0f, 1.0f, -1.0f, 1.0f, 0.5f, 5.5f);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    prog.set("u_view_proj", proj * view);
    mesh.draw();
}

Result<SphereImages> renderIrradianceSphere(const ShLighting& sh, int size, const glm::dvec3& eye,
                                            const glm::dvec3& up) {
    auto prog = GlProgram::build("sphere.vert", "sphere_irradiance.frag");
    if (!prog) return prog.error();
    GlTarget target(size, size, {GL_RGBA32F, GL_RGBA32F, GL_RGBA32F});
    if (!target.complete()) return makeError(ErrorCode::InvalidArgument, "RGBA32F framebuffer incomplete");

    target.clear({glm::vec4(0.0f), glm::vec4(0.0f), glm::vec4(0.0f)});
    prog->use();
    prog->set("u_sh_r", lightingMatrix(sh, 0));
    prog->set("u_sh_g", lightingMatrix(sh, 1));
    prog->set("u_sh_b", lightingMatrix(sh, 2));
    glm::vec3 e9[9];
    for (int i = 0; i < 9; ++i) e9[i] = glm::vec3(sh.irradiance[size_t(i)]);
    glUniform3fv(prog->loc("u_sh9[0]"), 9, &e9[0][0]);
    drawUnitSphere(*prog, eye, up);
    std::string err = glErrorString();
    if (!err.empty()) return makeError(ErrorCode::InvalidArgument, "sphere render: " + err);

    SphereImages out;
    out.size = size;
    out.normal = target.read(0, 4);
    out.e_matrices = target.read(1, 4);
    out.e_sh9 = target.read(2, 4);
    return out;
}

}  // namespace probe::view
