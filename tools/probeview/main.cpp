// SPDX-License-Identifier: Apache-2.0
// probeview: the OSMesa renderer that validates probe's outputs visually (SPEC 5).
#include <iostream>

#include "cli_common.h"
#include "osmesa_context.h"

int main(int argc, char** argv) {
    using namespace probe;
    cli::initProcess();
    cli::Reporter rep("probeview");
    CLI::App app{"probeview: render SH lighting and shadow maps with OSMesa (SPEC 5)"};
    bool gl_info = false;
    app.add_flag("--gl-info", gl_info, "print the OpenGL version and renderer and exit");
    int code = 0;
    if (!cli::parse(app, argc, argv, rep, code)) return code;
    auto ctx = view::OsMesaContext::create();
    if (!ctx) return rep.error(ctx.error());
    if (gl_info) {
        std::cout << (*ctx)->version() << "\n" << (*ctx)->renderer() << "\n" << (*ctx)->glslVersion() << "\n";
        return cli::kExitOk;
    }
    return cli::kExitOk;
}
