// SPDX-License-Identifier: Apache-2.0
// shproject: HDR environment map -> SH lighting coefficients, irradiance matrices and engine
// profiles (docs/shproject.md). Parses options, calls libprobe, writes atomically, exits.
#include <atomic>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include <probe/env_input.h>
#include <probe/image_io.h>
#include <probe/parallel.h>
#include <probe/sh.h>
#include <probe/sh_document.h>
#include <probe/sh_profiles.h>

#include "cli_common.h"

namespace {

using probe::cli::Reporter;
namespace fs = std::filesystem;

struct Options {
    std::vector<std::string> inputs;
    std::string faces, output, out_dir, layout = "auto", convention, up = "y", rotate, window = "none", format = "json";
    std::string unity_frame = "gltf-import", colorspace, working_space = "lin_rec709", nonfinite = "error", channels;
    double rotate_y = 0.0, clamp = 0.0;
    std::string cutoff;
    bool flip_x = false, quiet = false;
    int order = 2, threads = 0;
    long long max_pixels = 1LL << 30;
};

// The validated, parsed form of the options.
struct Job {
    probe::EnvInputOptions env;
    probe::Window window = probe::Window::None;
    std::optional<double> cutoff;
    probe::ShProfile profile = probe::ShProfile::Json;
    probe::UnityFrame unity_frame = probe::UnityFrame::GltfImport;
};

// The command-line form of the hints libprobe's errors carry (docs/shproject.md#errors-and-exit-codes).
const probe::cli::HintTable kHints = {
    {probe::ErrorHint::Layout, "; pass --layout"},
    {probe::ErrorHint::LayoutSquare, ": pass --layout angular or --layout mirrorball"},
    {probe::ErrorHint::LatLongConvention, "; pass --latlong-convention"},
    {probe::ErrorHint::Channels, "; pick a layer or part with --channels"},
    {probe::ErrorHint::MaxPixels, "; raise --max-pixels"},
    {probe::ErrorHint::NonfiniteZeroOrClamp, "; use --nonfinite zero or --nonfinite clamp to accept them"},
};

// The SH document of one projected input (docs/shproject.md#json-output).
probe::ShDocument shDocument(const Job& job, const std::string& path_label, const probe::EnvProjection& p) {
    const probe::WindowChoice w = probe::resolveWindow(p.radiance, job.window, job.cutoff);
    probe::ShDocumentConvention conv;
    conv.window = w.window;
    conv.cutoff = w.cutoff;
    conv.transform = p.transform;
    conv.working_space = job.env.working_space;
    probe::ShDocument doc = probe::ShDocument::fromRadiance(probe::cli::versionString("shproject"),
                                                            probe::applyWindow(p.radiance, w), conv);
    doc.input = probe::ShDocumentInput{path_label,     p.layout.layout, p.layout.convention,
                                       p.layout.width, p.layout.height, p.colorspace};
    doc.stats = probe::ShDocumentStats{
        p.stats.solid_angle,    p.stats.min, p.stats.max, p.stats.mean_radiance, p.stats.nonfinite_pixels,
        p.stats.negative_pixels};
    return doc;
}

// Renders the output of one projected input: the SH document, a profile document, or a text profile.
probe::Result<std::string> render(const Job& job, const std::string& path_label, const probe::EnvProjection& p) {
    const probe::ShDocument doc = shDocument(job, path_label, p);
    if (job.profile == probe::ShProfile::Json) return probe::cli::prettyJson(doc.toJson());
    if (!probe::shProfileIsJson(job.profile))
        return probe::renderShProfile(job.profile, *doc.radiance, job.unity_frame);
    auto profile = doc.toProfileJson(job.profile, job.unity_frame);
    if (!profile) return profile.error();
    return probe::cli::prettyJson(*profile);
}

std::string extensionFor(probe::ShProfile p) {
    switch (p) {
        case probe::ShProfile::Filament:
            return ".txt";
        case probe::ShProfile::Glsl:
            return ".glsl";
        case probe::ShProfile::Hlsl:
            return ".hlsl";
        default:
            return ".json";
    }
}

// Checks option values and combinations; returns the exit code (0 = fine).
int buildJob(const Options& o, const Reporter& rep, Job& job) {
    auto usage = [&](const std::string& msg) { return rep.error(probe::cli::kExitUsage, "", msg); };
    if (!o.faces.empty() && !o.inputs.empty()) return usage("--faces excludes positional inputs");
    if (o.faces.empty() && o.inputs.empty()) return usage("no input: give INPUT... or --faces (see --help)");
    if (o.inputs.size() > 1 && o.out_dir.empty())
        return usage("several inputs need --out-dir DIR (one output file each)");
    if (!o.out_dir.empty() && !o.output.empty()) return usage("-o and --out-dir are exclusive");
    if (o.layout != "auto") {
        auto l = probe::parseLayout(o.layout);
        if (!l || *l == probe::Layout::Faces)
            return usage("unknown --layout '" + o.layout +
                         "' (latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, angular, mirrorball; use "
                         "--faces for six files)");
        job.env.layout = l;
    }
    if (!o.convention.empty()) job.env.convention = probe::parseConvention(o.convention);
    if (o.up == "z")
        job.env.frame.up_z = true;
    else if (o.up != "y")
        return usage("--up takes y or z");
    job.env.frame.rotate_y_deg = o.rotate_y;
    job.env.frame.flip_x = o.flip_x;
    if (!o.rotate.empty()) {
        double q[4];
        char tail;
        std::istringstream ss(o.rotate);
        ss.imbue(std::locale::classic());
        char c1, c2, c3;
        if (!(ss >> q[0] >> c1 >> q[1] >> c2 >> q[2] >> c3 >> q[3]) || c1 != ',' || c2 != ',' || c3 != ',' ||
            (ss >> tail))
            return usage("--rotate takes a quaternion QX,QY,QZ,QW");
        const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
        if (!(n > 1e-12) || !std::isfinite(n)) return usage("--rotate quaternion must be finite and non-zero");
        job.env.frame.rotate = glm::dquat(q[3], q[0], q[1], q[2]);
    }
    auto w = probe::parseWindow(o.window);
    if (!w) return usage("unknown --window '" + o.window + "' (none, hann, lanczos, sinc4, auto)");
    job.window = *w;
    if (o.cutoff == "auto") {
        // cmgen's spelling: sinc4 with the automatic (largest ringing-free) cutoff.
        if (job.window != probe::Window::Sinc4 && job.window != probe::Window::Auto)
            return usage("--window-cutoff auto goes with --window sinc4 (or --window auto)");
        job.window = probe::Window::Auto;
    } else if (!o.cutoff.empty()) {
        double c = 0.0;
        std::istringstream ss(o.cutoff);
        ss.imbue(std::locale::classic());
        char tail;
        if (!(ss >> c) || (ss >> tail) || !(c > 0.0) || !std::isfinite(c))
            return usage("--window-cutoff takes a positive number or auto");
        job.cutoff = c;
    }
    auto f = probe::parseShProfile(o.format);
    if (!f)
        return usage("unknown --format '" + o.format + "' (json, threejs, gltf, babylon, filament, unity, glsl, hlsl)");
    job.profile = *f;
    if (job.profile != probe::ShProfile::Json && o.order < 2)
        return usage("--format " + o.format + " needs --order >= 2");
    auto uf = probe::parseUnityFrame(o.unity_frame);
    if (!uf) return usage("unknown --unity-frame '" + o.unity_frame + "' (gltf-import, skybox)");
    job.unity_frame = *uf;
    if (o.nonfinite == "error")
        job.env.project.nonfinite = probe::NonfinitePolicy::Error;
    else if (o.nonfinite == "zero")
        job.env.project.nonfinite = probe::NonfinitePolicy::Zero;
    else if (o.nonfinite == "clamp")
        job.env.project.nonfinite = probe::NonfinitePolicy::Clamp;
    else
        return usage("--nonfinite takes error, zero or clamp");
    if (o.clamp < 0) return usage("--clamp must be positive");
    job.env.project.clamp_max = o.clamp;
    job.env.project.order = o.order;
    job.env.project.exec.threads = o.threads;
    job.env.colorspace = o.colorspace;
    job.env.working_space = o.working_space;
    job.env.read.max_pixels = o.max_pixels;
    job.env.read.channels = o.channels;
    job.env.read.threads = o.threads;
    return 0;
}

// Projects one input (one file or the six faces) and renders it; returns the exit code.
int runOne(const Job& base, const std::vector<std::string>& paths, const std::string& label,
           const std::string& out_path, const Reporter& rep, int threads, bool progress) {
    Job job = base;
    job.env.paths = paths;
    job.env.project.exec.threads = threads;
    std::unique_ptr<probe::cli::Progress> bar;
    if (progress) {
        bar = std::make_unique<probe::cli::Progress>("shproject", rep.quiet());
        job.env.project.exec.progress = [&](long long d, long long t) { bar->update(d, t); };
    }
    auto p = probe::projectEnvironmentFile(job.env);
    if (bar) bar->finish();
    if (!p) return rep.error(p.error());
    for (const auto& wmsg : p->warnings) rep.warning(label, wmsg);
    auto text = render(job, label, *p);
    if (!text) return rep.error(probe::cli::kExitUsage, label, rep.describe(text.error()));
    if (out_path.empty()) {
        std::cout << *text << std::flush;
        if (!std::cout) return rep.error(probe::cli::kExitOutput, "-", "cannot write to standard output");
        return 0;
    }
    probe::Status st = probe::writeTextAtomic(out_path, *text);
    if (!st) return rep.error(st.error());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    probe::cli::initProcess();
    CLI::App app{
        "shproject: project HDR environment maps onto spherical harmonics (SH coefficients, "
        "Ramamoorthi-Hanrahan irradiance matrices, engine profiles)"};
    probe::cli::addVersionFlag(app, "shproject");
    Options o;
    app.add_option("input", o.inputs, "environment map(s): EXR, Radiance .hdr, PFM, or any OpenImageIO format");
    app.add_option("--faces", o.faces, "six cube faces: PX,NX,PY,NY,PZ,NZ or a pattern with %s (px nx py ny pz nz)");
    app.add_option("-o,--output", o.output, "output file (default: standard output)");
    app.add_option("--out-dir", o.out_dir, "output folder for several inputs (one file each, named after the input)");
    app.add_option("--layout", o.layout,
                   "auto, latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, angular, mirrorball");
    app.add_option("--latlong-convention", o.convention, "gltf (three.js, Blender) or openexr (ImfEnvmap, USD, cmgen)")
        ->check(CLI::IsMember({"gltf", "openexr"}));
    app.add_option("--up", o.up, "up axis of the map: y (default) or z (pbrt, Mitsuba, V-Ray)");
    app.add_option("--rotate-y", o.rotate_y, "rotate the environment about +Y by DEG (right-hand rule)");
    app.add_option("--rotate", o.rotate, "rotate by the quaternion QX,QY,QZ,QW (after --rotate-y)");
    app.add_flag("--flip-x", o.flip_x, "mirror x (applied last)");
    app.add_option("--order", o.order, "highest SH band (0..8, default 2)")->check(CLI::Range(0, 8));
    app.add_option("--window", o.window,
                   "none, hann, lanczos, sinc4, auto (sinc4 with the largest ringing-free cutoff)");
    app.add_option("--window-cutoff", o.cutoff,
                   "window cutoff w, or auto (default order + 1; the upper bound of --window auto)");
    app.add_option("--format", o.format, "json, threejs, gltf, babylon, filament, unity, glsl, hlsl");
    app.add_option("--unity-frame", o.unity_frame,
                   "gltf-import (UnityGLTF, default) or skybox (Unity's panoramic skybox)");
    app.add_option("--colorspace", o.colorspace, "input colour space (OpenColorIO name), overriding the file's");
    app.add_option("--working-space", o.working_space, "lin_rec709 (default) or ACEScg");
    app.add_option("--nonfinite", o.nonfinite, "NaN/Inf pixels: error (default), zero, clamp");
    app.add_option("--clamp", o.clamp, "clamp radiance to MAX (and +Inf under --nonfinite clamp)");
    app.add_option("--max-pixels", o.max_pixels, "refuse images with more pixels (default 2^30)")
        ->check(CLI::PositiveNumber);
    app.add_option("--channels", o.channels, "EXR layer name or part:N (default: the first RGB(A) set)");
    app.add_option("--threads", o.threads, "worker threads (0 = all cores)")->check(CLI::NonNegativeNumber);
    probe::cli::addCommonFlags(app, o.quiet);

    Reporter rep("shproject", kHints);
    int code = 0;
    if (!probe::cli::parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    if (o.working_space != "lin_rec709" && o.working_space != "ACEScg")
        return rep.error(probe::cli::kExitUsage, "", "--working-space takes lin_rec709 or ACEScg");

    Job job;
    if (int c = buildJob(o, rep, job)) return c;

    if (!o.faces.empty()) {
        auto faces = probe::cli::expandFaces(o.faces);
        if (!faces) return rep.error(probe::cli::kExitUsage, "", faces.error().message);
        std::string out = o.output;
        if (!o.out_dir.empty()) out = (fs::path(o.out_dir) / ("faces" + extensionFor(job.profile))).string();
        return runOne(job, *faces, o.faces, out, rep, o.threads, true);
    }
    if (o.out_dir.empty()) return runOne(job, {o.inputs[0]}, o.inputs[0], o.output, rep, o.threads, true);

    // Batch: one output per input, named after its stem; the same stem twice is a usage error.
    std::set<std::string> stems;
    std::vector<std::string> outs;
    for (const auto& in : o.inputs) {
        const std::string stem = fs::path(in).stem().string();
        if (!stems.insert(stem).second)
            return rep.error(probe::cli::kExitUsage, in,
                             "two inputs have the stem '" + stem + "': their outputs would collide in --out-dir");
        outs.push_back((fs::path(o.out_dir) / (stem + extensionFor(job.profile))).string());
    }
    std::error_code ec;
    fs::create_directories(o.out_dir, ec);
    if (ec) return rep.error(probe::cli::kExitOutput, o.out_dir, "cannot create the output folder: " + ec.message());
    std::atomic<int> worst{0};
    std::atomic<long long> done{0};
    std::mutex mu;
    probe::cli::Progress bar("shproject", o.quiet);
    probe::ExecOptions outer;
    outer.threads = o.threads;
    // Inputs run in parallel, each projection on one thread: results do not depend on either.
    probe::parallelFor(outer, (long long)o.inputs.size(), [&](long long k) {
        const int c = runOne(job, {o.inputs[k]}, o.inputs[k], outs[k], rep, 1, false);
        int prev = worst.load();
        while (c > prev && !worst.compare_exchange_weak(prev, c)) {
        }
        std::lock_guard<std::mutex> lock(mu);
        bar.update(++done, (long long)o.inputs.size());
    });
    bar.finish();
    return worst.load();
}
