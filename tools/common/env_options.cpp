// SPDX-License-Identifier: Apache-2.0
#include "env_options.h"

#include <cmath>
#include <sstream>

namespace probe::cli {

// docs/cli.md#shared-options: the names, values, ranges and help text below are the same in
// every tool that has the option.

CLI::Option* addInputLayoutOption(CLI::App& app, std::string& layout, const std::string& name) {
    return app
        .add_option(name, layout,
                    "layout of the input: auto (the file's attributes, then its aspect ratio) or a layout name")
        ->check(CLI::IsMember({"auto", "latlong", "hcross", "vcross", "hstrip", "vstrip", "cube3x2", "exrcube",
                               "angular", "mirrorball"}));
}

CLI::Option* addConventionOption(CLI::App& app, std::string& convention, const std::string& name) {
    return app
        .add_option(name, convention,
                    "lat-long convention of the input: gltf (three.js, Blender) or openexr (ImfEnvmap, USD, cmgen); "
                    "default: the file's, else gltf; shproject's engine formats: the engine's reading")
        ->check(CLI::IsMember({"gltf", "openexr"}));
}

CLI::Option* addNonfiniteOption(CLI::App& app, std::string& policy, bool with_clamp) {
    if (!with_clamp)
        return app.add_option("--nonfinite", policy, "NaN/Inf pixels: error (fail), zero (count as black)")
            ->check(CLI::IsMember({"error", "zero"}));
    return app
        .add_option("--nonfinite", policy,
                    "NaN/Inf pixels: error (fail), zero (count as black), clamp (NaN 0, Inf +-MAX of --clamp)")
        ->check(CLI::IsMember({"error", "zero", "clamp"}));
}

CLI::Option* addNegativeOption(CLI::App& app, std::string& policy) {
    return app
        .add_option("--negative", policy,
                    "pixels with a negative channel: keep (warn once per file), zero (set those channels to 0), "
                    "error (fail)")
        ->check(CLI::IsMember({"keep", "zero", "error"}));
}

CLI::Option* addMaxPixelsOption(CLI::App& app, long long& max_pixels) {
    return app.add_option("--max-pixels", max_pixels, "refuse inputs that decode to more pixels than this")
        ->check(CLI::PositiveNumber);
}

CLI::Option* addThreadsOption(CLI::App& app, int& threads) {
    return app.add_option("--threads", threads, "worker threads (0 = all cores)")->check(CLI::Range(0, 1024));
}

void addWindowOptions(CLI::App& app, std::string& window, std::string& cutoff) {
    app.add_option("--window", window,
                   "SH window: none, hann, lanczos, sinc4, auto (sinc4, largest ringing-free cutoff)")
        ->check(CLI::IsMember({"none", "hann", "lanczos", "sinc4", "auto"}));
    app.add_option("--window-cutoff", cutoff,
                   "window cutoff w > 0, or auto (with --window sinc4: --window auto); default order + 1");
}

NegativePolicy negativePolicy(const std::string& name) {
    if (name == "zero") return NegativePolicy::Zero;
    if (name == "error") return NegativePolicy::Error;
    return NegativePolicy::Keep;
}

Result<WindowRequest> parseWindowRequest(const std::string& window, const std::string& cutoff) {
    WindowRequest out;
    const std::optional<Window> w = parseWindow(window);
    if (!w)
        return makeError(ErrorCode::InvalidArgument,
                         "unknown --window '" + window + "' (none, hann, lanczos, sinc4, auto)");
    out.window = *w;
    if (cutoff == "auto") {
        // cmgen's spelling: sinc4 with the automatic (largest ringing-free) cutoff.
        if (out.window != Window::Sinc4 && out.window != Window::Auto)
            return makeError(ErrorCode::InvalidArgument,
                             "--window-cutoff auto goes with --window sinc4 (or --window auto)");
        out.window = Window::Auto;
    } else if (!cutoff.empty()) {
        double c = 0.0;
        std::istringstream ss(cutoff);
        ss.imbue(std::locale::classic());
        char tail;
        if (!(ss >> c) || (ss >> tail) || !(c > 0.0) || !std::isfinite(c))
            return makeError(ErrorCode::InvalidArgument, "--window-cutoff takes a positive number or auto");
        out.cutoff = c;
    }
    return out;
}

void addEnvOptions(CLI::App& app, EnvFlags& f) {
    app.add_option("input", f.inputs, "environment map(s): EXR, Radiance .hdr, PFM, or any OpenImageIO format");
    app.add_option("--faces", f.faces, "six cube faces: PX,NX,PY,NY,PZ,NZ or a pattern with %s (px nx py ny pz nz)");
    addInputLayoutOption(app, f.layout);
    addConventionOption(app, f.convention);
    app.add_option("--up", f.up, "up axis of the map: y, or z (pbrt, Mitsuba, V-Ray)")
        ->check(CLI::IsMember({"y", "z"}));
    app.add_option("--rotate-y", f.rotate_y, "rotate the environment about +Y by DEG (right-hand rule)");
    app.add_option("--rotate", f.rotate, "rotate by the quaternion QX,QY,QZ,QW (after --rotate-y)");
    app.add_flag("--flip-x", f.flip_x, "mirror x (applied last)");
    app.add_option("--colorspace", f.colorspace, "input colour space (OpenColorIO name), overriding the file's");
    app.add_option("--working-space", f.working_space, "colour space of the results")
        ->check(CLI::IsMember({"lin_rec709", "ACEScg"}));
    addNonfiniteOption(app, f.nonfinite);
    addNegativeOption(app, f.negative);
    app.add_option("--clamp", f.clamp, "clamp radiance to MAX (and +Inf under --nonfinite clamp); 0 = off")
        ->check(CLI::NonNegativeNumber);
    addMaxPixelsOption(app, f.max_pixels);
    app.add_option("--channels", f.channels, "EXR layer name or part:N (default: the first RGB(A) set)");
    addThreadsOption(app, f.threads);
}

int buildEnvInput(const EnvFlags& o, const Reporter& rep, EnvInputOptions& env) {
    auto usage = [&](const std::string& msg) { return rep.error(kExitUsage, "", msg); };
    if (!o.faces.empty() && !o.inputs.empty()) return usage("--faces excludes positional inputs");
    if (o.faces.empty() && o.inputs.empty()) return usage("no input: give INPUT... or --faces (see --help)");
    if (o.layout != "auto") env.layout = parseLayout(o.layout);
    if (!o.convention.empty()) env.convention = parseConvention(o.convention);
    env.frame.up_z = o.up == "z";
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
    env.project.nonfinite = o.nonfinite == "zero"    ? NonfinitePolicy::Zero
                            : o.nonfinite == "clamp" ? NonfinitePolicy::Clamp
                                                     : NonfinitePolicy::Error;
    env.negative = negativePolicy(o.negative);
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
