// SPDX-License-Identifier: Apache-2.0
#include "env_options.h"

#include "completion.h"

#include <cmath>
#include <sstream>

namespace probe::cli {

void addEnvOptions(CLI::App& app, EnvFlags& f) {
    app.add_option("input", f.inputs, "environment map(s): EXR, Radiance .hdr, PFM, or any OpenImageIO format");
    app.add_option("--faces", f.faces, "six cube faces: PX,NX,PY,NY,PZ,NZ or a pattern with %s (px nx py ny pz nz)");
    app.add_option("--layout", f.layout,
                   "auto, latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, angular, mirrorball")
        ->check(listedValues({"auto", "latlong", "hcross", "vcross", "hstrip", "vstrip", "cube3x2", "exrcube",
                              "angular", "mirrorball"}));
    app.add_option("--latlong-convention", f.convention, "gltf (three.js, Blender) or openexr (ImfEnvmap, USD, cmgen)")
        ->check(CLI::IsMember({"gltf", "openexr"}));
    app.add_option("--up", f.up, "up axis of the map: y (default) or z (pbrt, Mitsuba, V-Ray)");
    app.add_option("--rotate-y", f.rotate_y, "rotate the environment about +Y by DEG (right-hand rule)");
    app.add_option("--rotate", f.rotate, "rotate by the quaternion QX,QY,QZ,QW (after --rotate-y)");
    app.add_flag("--flip-x", f.flip_x, "mirror x (applied last)");
    app.add_option("--colorspace", f.colorspace, "input colour space (OpenColorIO name), overriding the file's");
    app.add_option("--working-space", f.working_space, "lin_rec709 (default) or ACEScg");
    app.add_option("--nonfinite", f.nonfinite, "NaN/Inf pixels: error (default), zero, clamp");
    app.add_option("--clamp", f.clamp, "clamp radiance to MAX (and +Inf under --nonfinite clamp)");
    app.add_option("--max-pixels", f.max_pixels, "refuse images with more pixels (default 2^30)")
        ->check(CLI::PositiveNumber);
    app.add_option("--channels", f.channels, "EXR layer name or part:N (default: the first RGB(A) set)");
    app.add_option("--threads", f.threads, "worker threads (0 = all cores)")->check(CLI::Range(0, 1024));
}

int buildEnvInput(const EnvFlags& o, const Reporter& rep, EnvInputOptions& env) {
    auto usage = [&](const std::string& msg) { return rep.error(kExitUsage, "", msg); };
    if (!o.faces.empty() && !o.inputs.empty()) return usage("--faces excludes positional inputs");
    if (o.faces.empty() && o.inputs.empty()) return usage("no input: give INPUT... or --faces (see --help)");
    if (o.working_space != "lin_rec709" && o.working_space != "ACEScg")
        return usage("--working-space takes lin_rec709 or ACEScg");
    if (o.layout != "auto") {
        auto l = parseLayout(o.layout);
        if (!l || *l == Layout::Faces)
            return usage("unknown --layout '" + o.layout +
                         "' (latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, angular, mirrorball; use "
                         "--faces for six files)");
        env.layout = l;
    }
    if (!o.convention.empty()) env.convention = parseConvention(o.convention);
    if (o.up == "z")
        env.frame.up_z = true;
    else if (o.up != "y")
        return usage("--up takes y or z");
    env.frame.rotate_y_deg = o.rotate_y;
    env.frame.flip_x = o.flip_x;
    if (!o.rotate.empty()) {
        double q[4];
        char tail, c1, c2, c3;
        std::istringstream ss(o.rotate);
        ss.imbue(std::locale::classic());
        if (!(ss >> q[0] >> c1 >> q[1] >> c2 >> q[2] >> c3 >> q[3]) || c1 != ',' || c2 != ',' || c3 != ',' ||
            (ss >> tail))
            return usage("--rotate takes a quaternion QX,QY,QZ,QW");
        const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(n > 1e-12) || !std::isfinite(n)) return usage("--rotate quaternion must be finite and non-zero");
        env.frame.rotate = glm::dquat(q[3], q[0], q[1], q[2]);
    }
    if (o.nonfinite == "error")
        env.project.nonfinite = NonfinitePolicy::Error;
    else if (o.nonfinite == "zero")
        env.project.nonfinite = NonfinitePolicy::Zero;
    else if (o.nonfinite == "clamp")
        env.project.nonfinite = NonfinitePolicy::Clamp;
    else
        return usage("--nonfinite takes error, zero or clamp");
    if (o.clamp < 0) return usage("--clamp must be positive");
    env.project.clamp_max = o.clamp;
    env.project.exec.threads = o.threads;
    env.colorspace = o.colorspace;
    env.working_space = o.working_space;
    env.read.max_pixels = o.max_pixels;
    env.read.channels = o.channels;
    env.read.threads = o.threads;
    return 0;
}

}  // namespace probe::cli
