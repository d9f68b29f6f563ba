// SPDX-License-Identifier: Apache-2.0
// shproject: HDR environment map -> SH lighting coefficients, irradiance matrices and engine
// profiles (docs/shproject.md). Parses options, calls libprobe, writes atomically, exits.
#include <atomic>
#include <filesystem>
#include <functional>
#include <iostream>
#include <mutex>
#include <optional>
#include <sstream>

#include <nlohmann/json.hpp>

#include <probe/env_input.h>
#include <probe/image_io.h>
#include <probe/parallel.h>
#include <probe/sh.h>
#include <probe/sh_document.h>
#include <probe/sh_profiles.h>

#include "cli_common.h"
#include "completion.h"
#include "env_options.h"

namespace {

using probe::cli::Reporter;
namespace fs = std::filesystem;

struct Options {
    probe::cli::EnvFlags env;
    std::string output, out_dir, window = "none", format = "json", unity_frame = "gltf-import", cutoff;
    std::optional<std::string> shader_prefix;
    bool quiet = false, extract_sun = false;
    int order = 2;
    probe::SunOptions sun;
};

// The validated, parsed form of the options.
struct Job {
    probe::EnvInputOptions env;
    probe::Window window = probe::Window::None;
    std::optional<double> cutoff;
    probe::ShProfile profile = probe::ShProfile::Json;
    probe::UnityFrame unity_frame = probe::UnityFrame::GltfImport;
    std::string shader_prefix = "probe";
    std::vector<std::string> inputs;  ///< every input of the run: no output may be one of them
};

// The command-line form of the hints libprobe's errors carry (docs/shproject.md#errors-and-exit-codes).
const probe::cli::HintTable kHints = {
    {probe::ErrorHint::Layout, "; pass --layout"},
    {probe::ErrorHint::LayoutSquare, ": pass --layout angular or --layout mirrorball"},
    {probe::ErrorHint::LatLongConvention, "; pass --latlong-convention"},
    {probe::ErrorHint::Channels, "; pick a layer or part with --channels"},
    {probe::ErrorHint::MaxPixels, "; raise --max-pixels"},
    {probe::ErrorHint::NonfiniteZeroOrClamp, "; use --nonfinite zero or --nonfinite clamp to accept them"},
    {probe::ErrorHint::Negative, probe::cli::kNegativeHint},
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
    doc.input = probe::ShDocumentInput{probe::cli::escapeText(path_label),
                                       p.layout.layout,
                                       p.layout.convention,
                                       p.latlong_source,
                                       p.layout.width,
                                       p.layout.height,
                                       p.colorspace};
    doc.stats = probe::ShDocumentStats{
        p.stats.solid_angle,    p.stats.min, p.stats.max, p.stats.mean_radiance, p.stats.nonfinite_pixels,
        p.stats.negative_pixels};
    if (job.env.sun) doc.sun = probe::ShDocumentSun{*job.env.sun, p.sun, p.sun_reason};
    return doc;
}

// Renders the output of one projected input: the SH document, a profile document, or a text profile.
probe::Result<std::string> render(const Job& job, const std::string& path_label, const probe::EnvProjection& p) {
    const probe::ShDocument doc = shDocument(job, path_label, p);
    if (job.profile == probe::ShProfile::Json) return probe::cli::prettyJson(doc.toJson());
    if (!probe::shProfileIsJson(job.profile))
        return probe::renderShProfile(job.profile, *doc.radiance, job.unity_frame, job.shader_prefix);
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
    if (int c = probe::cli::buildEnvInput(o.env, rep, job.env)) return c;
    if (o.env.inputs.size() > 1 && o.out_dir.empty())
        return usage("several inputs need --out-dir DIR (one output file each)");
    if (!o.out_dir.empty() && !o.output.empty()) return usage("-o and --out-dir are exclusive");
    auto w = probe::cli::parseWindowRequest(o.window, o.cutoff);
    if (!w) return usage(w.error().message);
    job.window = w->window;
    job.cutoff = w->cutoff;
    auto f = probe::parseShProfile(o.format);
    if (!f)
        return usage("unknown --format '" + o.format + "' (json, threejs, gltf, babylon, filament, unity, glsl, hlsl)");
    job.profile = *f;
    // docs/profiles.md#engine-mappings: the engine's reading unless --latlong-convention is given.
    job.env.reading = probe::shProfileReading(job.profile);
    if (job.profile != probe::ShProfile::Json && o.order < 2)
        return usage("--format " + o.format + " needs --order >= 2");
    auto uf = probe::parseUnityFrame(o.unity_frame);
    if (!uf) return usage("unknown --unity-frame '" + o.unity_frame + "' (gltf-import, skybox)");
    job.unity_frame = *uf;
    if (o.shader_prefix) {
        // docs/profiles.md#shader-names
        if (job.profile != probe::ShProfile::Glsl && job.profile != probe::ShProfile::Hlsl)
            return usage("--glsl-prefix/--hlsl-prefix go with --format glsl or --format hlsl");
        if (!probe::isShaderPrefix(*o.shader_prefix))
            return usage("--glsl-prefix '" + probe::cli::escapeText(*o.shader_prefix) +
                         "' is not an identifier prefix (a letter or '_', then letters, digits and single '_'; "
                         "not gl_...; at most " +
                         std::to_string(probe::kMaxShaderPrefix) + " characters)");
        job.shader_prefix = *o.shader_prefix;
    }
    job.env.project.order = o.order;
    if (o.extract_sun && !probe::shProfileIsJson(job.profile))
        return usage("--format " + o.format + " has no place for the sun: use --extract-sun with a JSON format");
    if (o.extract_sun) job.env.sun = o.sun;
    return 0;
}

// How runOne reports its rows: `update` per row (from the thread running it), `end` before any
// message (a bar on the terminal is cleared first).
struct RowProgress {
    std::function<void(long long, long long)> update;
    std::function<void()> end;
};

// Projects one input (one file or the six faces) and renders it; returns the exit code.
int runOne(const Job& base, const std::vector<std::string>& paths, const std::string& label,
           const std::string& out_path, const Reporter& rep, int threads, const RowProgress& progress) {
    Job job = base;
    job.env.paths = paths;
    job.env.project.exec.threads = threads;
    job.env.project.exec.progress = progress.update;
    auto p = probe::projectEnvironmentFile(job.env);
    if (progress.end) progress.end();
    if (!p) return rep.error(p.error());
    for (const auto& wmsg : p->warnings) rep.warning(label, wmsg);
    auto text = render(job, label, *p);
    if (!text) return rep.error(probe::cli::kExitUsage, label, rep.describe(text.error()));
    if (out_path.empty()) {
        std::cout << *text << std::flush;
        if (!std::cout) return rep.error(probe::cli::kExitOutput, "-", "cannot write to standard output");
        return 0;
    }
    probe::Status st = probe::writeTextAtomic(out_path, *text, job.inputs);
    if (!st) return rep.error(st.error());
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    probe::cli::initProcess();
    CLI::App app{
        "shproject: project HDR environment maps onto spherical harmonics (SH coefficients, "
        "Ramamoorthi-Hanrahan irradiance matrices, engine profiles)"};
    Options o;
    probe::cli::addEnvOptions(app, o.env);
    app.add_option("-o,--output", o.output, "output file (default: standard output)");
    app.add_option("--out-dir", o.out_dir, "output folder for several inputs (one file each, named after the input)");
    app.add_option("--order", o.order, "highest SH band (0..8, default 2)")->check(CLI::Range(0, 8));
    probe::cli::addWindowOptions(app, o.window, o.cutoff);
    app.add_option("--format", o.format, "json, threejs, gltf, babylon, filament, unity, glsl, hlsl")
        ->check(CLI::IsMember({"json", "threejs", "gltf", "babylon", "filament", "unity", "glsl", "hlsl"}));
    app.add_option("--glsl-prefix,--hlsl-prefix", o.shader_prefix,
                   "with --format glsl or hlsl: prefix of the generated names, NAMEIrradiance and NAMEMr/g/b "
                   "(default probe)");
    app.add_option("--unity-frame", o.unity_frame, "gltf-import (UnityGLTF) or skybox (Unity's panoramic skybox)")
        ->check(CLI::IsMember({"gltf-import", "skybox"}));
    auto* extract =
        app.add_flag("--extract-sun", o.extract_sun,
                     "separate the sun (docs/sun.md): the coefficients are the residual's, the JSON gains \"sun\"");
    app.add_option("--sun-threshold", o.sun.threshold,
                   "sun region: luminance >= this x the map's mean luminance (default 100)")
        ->check(CLI::PositiveNumber)
        ->needs(extract);
    app.add_option("--sun-max-radius", o.sun.max_radius_deg,
                   "largest angular radius of a sun, degrees (default 5; at most 45)")
        ->check(CLI::Range(0.001, 45.0))
        ->needs(extract);
    app.add_option("--sun-min-share", o.sun.min_share,
                   "smallest share of the map's luminous flux a sun carries (default 0.1)")
        ->check(CLI::Range(0.0, 1.0))
        ->needs(extract);
    probe::cli::addCommonFlags(app, o.quiet);

    Reporter rep("shproject", kHints);
    int code = 0;
    if (!probe::cli::parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);

    Job job;
    if (int c = buildJob(o, rep, job)) return c;

    job.inputs = o.env.inputs;
    probe::cli::Progress bar("shproject", o.quiet);
    const RowProgress single{[&](long long d, long long t) { bar.update(d, t); }, [&] { bar.finish(); }};
    if (!o.env.faces.empty()) {
        auto faces = probe::cli::expandFaces(o.env.faces);
        if (!faces) return rep.error(probe::cli::kExitUsage, "", faces.error().message);
        job.inputs = *faces;
        std::string out = o.output;
        if (!o.out_dir.empty()) out = (fs::path(o.out_dir) / ("faces" + extensionFor(job.profile))).string();
        return runOne(job, *faces, o.env.faces, out, rep, o.env.threads, single);
    }
    if (o.out_dir.empty()) return runOne(job, {o.env.inputs[0]}, o.env.inputs[0], o.output, rep, o.env.threads, single);

    // Batch: one output per input, named after its stem; the same stem twice is a usage error.
    std::vector<std::string> outs;
    if (int c = probe::cli::batchOutputs(o.env.inputs, o.out_dir, extensionFor(job.profile), rep, outs)) return c;
    std::atomic<int> worst{0};
    // Progress per row (docs/cli.md#progress): the share of its rows each input has done, summed
    // over the inputs, in thousandths of an input.
    std::mutex mu;
    std::vector<long long> permille(o.env.inputs.size(), 0);
    long long permille_sum = 0;
    const long long permille_total = 1000 * (long long)o.env.inputs.size();
    probe::ExecOptions outer;
    outer.threads = o.env.threads;
    // Inputs run in parallel, each projection on one thread: results do not depend on either.
    probe::parallelFor(outer, (long long)o.env.inputs.size(), [&](long long k) {
        const RowProgress rows{[&, k](long long d, long long t) {
                                   const long long now = t > 0 ? 1000 * d / t : 0;
                                   std::lock_guard<std::mutex> lock(mu);
                                   permille_sum += now - permille[size_t(k)];
                                   permille[size_t(k)] = now;
                                   bar.update(permille_sum, permille_total);
                               },
                               {}};
        const int c = runOne(job, {o.env.inputs[k]}, o.env.inputs[k], outs[k], rep, 1, rows);
        int prev = worst.load();
        while (c > prev && !worst.compare_exchange_weak(prev, c)) {
        }
        std::lock_guard<std::mutex> lock(mu);
        permille_sum += 1000 - permille[size_t(k)];  // an input that failed early counts as done
        permille[size_t(k)] = 1000;
        bar.update(permille_sum, permille_total);
    });
    bar.finish();
    return worst.load();
}
