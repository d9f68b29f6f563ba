// SPDX-License-Identifier: Apache-2.0
// irradiance: irradiance environment maps from an environment map or from shproject's SH
// coefficients, by SH evaluation or the exact cosine convolution, and their comparison (docs/irradiance.md).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_common.h"
#include <probe/color.h>
#include <probe/image_io.h>
#include <probe/irradiance.h>
#include <probe/sh.h>

using namespace probe;
using namespace probe::cli;
using nlohmann::json;

#if defined(PROBE_VERSION)
#define PROBE_TOOL_VERSION PROBE_VERSION
#else
#define PROBE_TOOL_VERSION "0.1.0"
#endif

namespace {

struct Options {
    std::vector<std::string> inputs;
    std::string output, sh_path, method = "sh", layout = "latlong", convention = "gltf";
    std::string input_layout = "auto", input_convention, size, window = "none", normalize = "E";
    std::string nonfinite = "error", report;
    std::optional<double> window_cutoff;
    int face = 0, order = -1, prefilter = 1, threads = 0;
    long long max_pixels = 1LL << 30;
    bool compare = false, quiet = false;
};

struct Failure {
    int code;
    std::string path, message;
};

// Output layout from --layout/--latlong-convention/--size/--face (defaults: 128x64 lat-long,
// 32-pixel cube faces, 128x128 disks).
Result<EnvLayout> outputLayout(const Options& o) {
    std::optional<Layout> l = parseLayout(o.layout);
    std::optional<LatLongConvention> c = parseConvention(o.convention);
    if (!l) return makeError(ErrorCode::InvalidArgument, "unknown --layout '" + o.layout + "'");
    if (!c)
        return makeError(ErrorCode::InvalidArgument,
                         "unknown --latlong-convention '" + o.convention + "' (gltf or openexr)");
    EnvLayout env{*l, *c, 0, 0};
    const bool cube = *l != Layout::LatLong && *l != Layout::Angular && *l != Layout::MirrorBall;
    if (o.face > 0 && !cube) return makeError(ErrorCode::InvalidArgument, "--face needs a cube layout; use --size WxH");
    if (!o.size.empty()) {
        int w = 0, h = 0;
        char x = 0, extra = 0;
        if (std::sscanf(o.size.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') || w <= 0 ||
            h <= 0 || w > 65536 || h > 65536)
            return makeError(ErrorCode::InvalidArgument, "--size must be WxH, e.g. 128x64 (got '" + o.size + "')");
        env.width = w;
        env.height = h;
    } else {
        int n = o.face > 0 ? o.face : 32;
        switch (*l) {
            case Layout::LatLong:
                env.width = 128, env.height = 64;
                break;
            case Layout::Angular:
            case Layout::MirrorBall:
                env.width = env.height = 128;
                break;
            case Layout::HCross:
                env.width = 4 * n, env.height = 3 * n;
                break;
            case Layout::VCross:
                env.width = 3 * n, env.height = 4 * n;
                break;
            case Layout::HStrip:
                env.width = 6 * n, env.height = n;
                break;
            case Layout::VStrip:
            case Layout::ExrCube:
                env.width = n, env.height = 6 * n;
                break;
            case Layout::Cube3x2:
                env.width = 3 * n, env.height = 2 * n;
                break;
            case Layout::Faces:
                env.width = env.height = n;
                break;
        }
    }
    if (Status st = validateLayout(env); !st)
        return makeError(ErrorCode::InvalidArgument, "output size: " + st.error().message);
    return env;
}

// Reads an environment map into the lin_rec709 working space; the layout comes from the file
// unless --input-layout is given.
struct EnvInput {
    EnvLayout layout;
    Image image;
};

Result<EnvInput> readEnv(const std::string& path, const Options& o, const Reporter& rep) {
    ReadOptions ro;
    ro.max_pixels = o.max_pixels;
    ro.threads = o.threads;
    Result<Image> img = readImage(path, ro);
    if (!img) return img.error();
    EnvInput e;
    e.image = std::move(*img);
    if (o.input_layout == "auto") {
        Result<EnvLayout> l = detectLayout(e.image.info.hints, e.image.width, e.image.height);
        if (!l) return makeError(l.error().code, l.error().message + " (or pass --input-layout)", path);
        e.layout = *l;
        if (!o.input_convention.empty()) e.layout.convention = *parseConvention(o.input_convention);
    } else {
        e.layout =
            EnvLayout{*parseLayout(o.input_layout),
                      o.input_convention.empty() ? LatLongConvention::Gltf : *parseConvention(o.input_convention),
                      e.image.width, e.image.height};
    }
    if (Status st = validateLayout(e.layout); !st) return makeError(ErrorCode::InputInvalid, st.error().message, path);
    if (e.image.info.ldr) rep.warning(path, "LDR input: clipped highlights (the sun) make the irradiance too dark");
    Result<std::unique_ptr<ColorConverter>> cc =
        e.image.info.chromaticities ? makeChromaticitiesConverter(*e.image.info.chromaticities, "lin_rec709")
                                    : makeColorConverter(e.image.info.colorspace, "lin_rec709");
    if (!cc)
        return makeError(cc.error().code == ErrorCode::NotBuilt ? ErrorCode::NotBuilt : ErrorCode::InputInvalid,
                         cc.error().message, path);
    if (!(*cc)->isIdentity()) (*cc)->apply(e.image.rgb.data(), (long long)e.image.width * e.image.height);
    return e;
}

// SH radiance of the request: from --sh or projected from the input; then order and window.
Result<ShCoeffs> shRadiance(const Options& o, const EnvInput* env, const ShJson* sh, const Reporter&) {
    ShCoeffs radiance;
    std::string prior_window = "none";
    if (sh) {
        radiance = sh->radiance;
        prior_window = sh->window;
        if (o.order > radiance.order)
            return makeError(ErrorCode::InvalidArgument,
                             "--order " + std::to_string(o.order) + " exceeds the order of the coefficients (" +
                                 std::to_string(radiance.order) + ")",
                             o.sh_path);
        if (o.order >= 0 && o.order < radiance.order) {
            radiance.rgb.resize(shCoeffCount(o.order));
            radiance.order = o.order;
        }
    } else {
        ProjectOptions po;
        po.order = o.order >= 0 ? o.order : 2;
        po.nonfinite = o.nonfinite == "zero" ? NonfinitePolicy::Zero : NonfinitePolicy::Error;
        po.exec.threads = o.threads;
        Result<ShCoeffs> r = projectSh(env->layout, env->image.rgb.data(), po);
        if (!r) return makeError(r.error().code, r.error().message, o.inputs[0]);
        radiance = std::move(*r);
    }
    const Window w = *parseWindow(o.window);
    if (w != Window::None && prior_window != "none")
        return makeError(
            ErrorCode::InvalidArgument,
            "the coefficients are already windowed (convention.window = " + prior_window + "); drop --window",
            o.sh_path);
    return applyWindow(radiance, resolveWindow(radiance, w, o.window_cutoff));
}

ExrImage toExr(const IrradianceMap& map, int image, const Options& o, const std::string& method, int order) {
    ExrImage x;
    x.width = map.layout.width;
    x.height = map.layout.height;
    x.channel_names = {"R", "G", "B"};
    const size_t per = size_t(x.width) * x.height;
    x.data.assign(3, std::vector<float>(per));
    for (size_t k = 0; k < per; ++k)
        for (int c = 0; c < 3; ++c) x.data[c][k] = map.rgb[(image * per + k) * 3 + c];
    x.string_attributes["probe:layout"] = std::string(layoutName(map.layout.layout));
    if (map.layout.layout == Layout::LatLong)
        x.string_attributes["probe:latlongConvention"] = std::string(conventionName(map.layout.convention));
    x.string_attributes["irradianceNormalization"] = o.normalize;
    x.string_attributes["probe:method"] = method;
    x.string_attributes["probe:workingSpace"] = "lin_rec709";
    if (method == "sh") {
        x.string_attributes["probe:shOrder"] = std::to_string(order);
        x.string_attributes["probe:window"] = o.window;
    }
    if (map.layout.layout == Layout::Faces) x.string_attributes["probe:face"] = std::to_string(image);
    // the OpenEXR envmap attribute only where the pixels follow ImfEnvmap exactly
    if (map.layout.layout == Layout::LatLong && map.layout.convention == LatLongConvention::OpenExr) x.envmap = 0;
    if (map.layout.layout == Layout::ExrCube) x.envmap = 1;
    return x;
}

// Adds the map's EXR (or six, for --layout faces) to the run's output set.
Status writeMap(AtomicFileSet& set, const IrradianceMap& map, const Options& o, const std::string& method, int order) {
    if (map.layout.layout != Layout::Faces) return set.addExr(o.output, toExr(map, 0, o, method, order));
    static const char* kNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};
    const size_t at = o.output.find("%s");
    for (int f = 0; f < 6; ++f) {
        std::string target = o.output;
        target.replace(at, 2, kNames[f]);
        if (Status st = set.addExr(target, toExr(map, f, o, method, order)); !st) return st;
    }
    return {};
}

// Refuses what the run could not write or hold: an -o the tool would not honour (it writes
// OpenEXR only) and an output size beyond the memory the process may use
// (docs/reliability.md#memory).
Status checkOutputRequest(const Options& o, const EnvLayout& out) {
    if (!o.output.empty() && o.output != "-") {
        const size_t dot = o.output.find_last_of("./");
        std::string ext = dot == std::string::npos || o.output[dot] != '.' ? "" : o.output.substr(dot);
        for (char& ch : ext) ch = char(std::tolower((unsigned char)ch));
        Result<detail::OutputTarget> t = detail::resolveOutputTarget(o.output);
        if (ext != ".exr" && !(t && t->kind != detail::OutputKind::Regular))
            return makeError(ErrorCode::InvalidArgument,
                             "irradiance writes OpenEXR only: name the output .exr (or '-' for standard output)",
                             o.output);
    }
    // Per output texel: 3 floats per map held (the SH map, the exact map for --compare or
    // --method exact) and 3 more for the EXR planes being written.
    const double texels = double(out.width) * double(out.height) * imageCount(out);
    const int maps = (o.method == "sh" || o.compare) + (o.method == "exact" || o.compare);
    const std::string what = !o.size.empty() ? "--size " + o.size
                             : o.face > 0    ? "--face " + std::to_string(o.face)
                                             : "the default output size";
    return checkMemory(texels * 12.0 * (maps + 1), what);
}

json statsJson(const ErrorStats& s) {
    return {
        {"mean_rel", s.mean_rel}, {"max_rel", s.max_rel}, {"rel_l2", s.rel_l2}, {"max_rel_to_max", s.max_rel_to_max}};
}

int printComparison(const IrradianceComparison& c, const json& meta, const Options& o, AtomicFileSet& set,
                    const Reporter& rep) {
    std::printf("%-10s %14s %14s %14s %14s\n", "channel", "mean_rel", "max_rel", "rel_L2", "max_rel_to_max");
    const std::pair<const char*, const ErrorStats*> rows[4] = {
        {"R", &c.r}, {"G", &c.g}, {"B", &c.b}, {"Y", &c.luminance}};
    for (const auto& [name, s] : rows)
        std::printf("%-10s %14.6e %14.6e %14.6e %14.6e\n", name, s->mean_rel, s->max_rel, s->rel_l2, s->max_rel_to_max);
    std::fflush(stdout);
    if (o.report.empty()) return kExitOk;
    json j = meta;
    j["generator"] = "irradiance " PROBE_TOOL_VERSION;
    j["definition"] =
        "rel = |A-B| / max(|B|, 1e-3 mean|B|); means and L2 weighted by texel solid angle "
        "(docs/conventions.md#errors-where-values-reach-zero)";
    j["errors"] = {
        {"r", statsJson(c.r)}, {"g", statsJson(c.g)}, {"b", statsJson(c.b)}, {"luminance", statsJson(c.luminance)}};
    if (Status st = set.addText(o.report, j.dump(2) + "\n"); !st) return rep.error(st.error());
    return kExitOk;
}

// Option combinations; returns the exit code (0 = fine).
int checkCombinations(const Options& o, const Reporter& rep) {
    const bool two_maps = o.compare && o.inputs.size() == 2;
    if (o.inputs.size() > (o.compare ? 2u : 1u))
        return rep.error(kExitUsage, "", "too many inputs (one INPUT, or two maps with --compare)");
    if (!o.sh_path.empty() && !o.inputs.empty())
        return rep.error(kExitUsage, "", "--sh replaces INPUT: give one or the other");
    if (o.sh_path.empty() && o.inputs.empty()) return rep.error(kExitUsage, "", "no input (INPUT or --sh FILE|-)");
    if (!o.compare && o.output.empty()) return rep.error(kExitUsage, "", "-o OUT.exr is required");
    if (two_maps && !o.output.empty()) return rep.error(kExitUsage, "", "--compare A.exr B.exr writes no map: drop -o");
    if (!o.report.empty() && !o.compare) return rep.error(kExitUsage, "", "--report needs --compare");
    if (o.compare && o.output == "-")
        return rep.error(kExitUsage, "", "--compare prints its table on standard output: give -o a file name");
    if (o.compare && !o.sh_path.empty())
        return rep.error(kExitUsage, "", "--compare needs the environment map (INPUT), not --sh");
    if (o.method == "exact" && !o.sh_path.empty())
        return rep.error(kExitUsage, "", "--method exact integrates the environment map: give INPUT instead of --sh");
    if (o.prefilter != 1 && o.method != "exact" && !o.compare)
        return rep.error(kExitUsage, "", "--prefilter applies to --method exact (or --compare)");
    if (!o.size.empty() && o.face > 0) return rep.error(kExitUsage, "", "--size and --face exclude each other");
    if (!o.input_convention.empty() && !parseConvention(o.input_convention))
        return rep.error(kExitUsage, "", "unknown --input-latlong-convention '" + o.input_convention + "'");
    if (o.input_layout != "auto" && !parseLayout(o.input_layout))
        return rep.error(kExitUsage, "", "unknown --input-layout '" + o.input_layout + "'");
    if (!parseWindow(o.window)) return rep.error(kExitUsage, "", "unknown --window '" + o.window + "'");
    return kExitOk;
}

int run(const Options& o, const Reporter& rep) {
    if (int c = checkCombinations(o, rep)) return c;
    const bool two_maps = o.compare && o.inputs.size() == 2;
    const IrradianceNormalization norm = *parseNormalization(o.normalize);
    ExecOptions exec;
    exec.threads = o.threads;
    // Every output of the run (the map or faces, the report) is committed together at the end.
    AtomicFileSet set;
    std::vector<std::string> inputs = o.inputs;
    if (!o.sh_path.empty()) inputs.push_back(o.sh_path);
    set.setInputs(inputs);
    auto commit = [&](int code) {
        if (code != kExitOk) return code;
        Status st = set.commit();
        return st ? kExitOk : rep.error(st.error());
    };

    if (two_maps) {  // compare two existing irradiance maps: A against the reference B
        Result<EnvInput> a = readEnv(o.inputs[0], o, rep);
        if (!a) return rep.error(a.error());
        Result<EnvInput> b = readEnv(o.inputs[1], o, rep);
        if (!b) return rep.error(b.error());
        IrradianceMap ma{a->layout, std::move(a->image.rgb)}, mb{b->layout, std::move(b->image.rgb)};
        Result<IrradianceComparison> c = compareIrradiance(ma, mb);
        if (!c) return rep.error(kExitInput, o.inputs[0], c.error().message);
        json meta = {{"a", escapeText(o.inputs[0])},
                     {"b", escapeText(o.inputs[1])},
                     {"layout", layoutName(mb.layout.layout)},
                     {"width", mb.layout.width},
                     {"height", mb.layout.height}};
        return commit(printComparison(*c, meta, o, set, rep));
    }

    Result<EnvLayout> out = outputLayout(o);
    if (!out) return rep.error(kExitUsage, "", out.error().message);
    if (Status st = checkOutputRequest(o, *out); !st) return rep.error(st.error());
    if (out->layout == Layout::Faces && !o.output.empty() && o.output.find("%s") == std::string::npos)
        return rep.error(kExitUsage, o.output, "--layout faces writes six files: put %s in -o (px nx py ny pz nz)");

    std::optional<ShJson> sh;
    std::optional<EnvInput> env;
    if (!o.sh_path.empty()) {
        Result<std::string> text = readTextInput(o.sh_path);
        if (!text) return rep.error(text.error());
        Result<ShJson> p = parseShJson(*text);
        if (!p) return rep.error(exitCodeFor(p.error().code), o.sh_path, p.error().message);
        sh = std::move(*p);
    } else {
        Result<EnvInput> e = readEnv(o.inputs[0], o, rep);
        if (!e) return rep.error(e.error());
        env = std::move(*e);
    }

    ExactOptions xo;
    xo.prefilter = o.prefilter;
    xo.nonfinite = o.nonfinite == "zero" ? NonfinitePolicy::Zero : NonfinitePolicy::Error;
    auto exact = [&]() -> Result<IrradianceMap> {
        // full resolution beyond the 1024x512 -> 128x64 budget (4.3e9 texel-normal pairs, ~0.35 s)
        const double pairs = double(env->image.width) * env->image.height * out->width * out->height *
                             imageCount(*out) / (double(o.prefilter) * o.prefilter);
        if (pairs > 4.0 * 1024 * 512 * 128 * 64)
            rep.note(o.inputs[0], "exact sum over " + std::to_string((long long)(pairs / 1e9)) +
                                      "e9 texel-normal pairs; --prefilter N is N^2 times faster (docs/irradiance.md)");
        Progress bar("irradiance: exact", o.quiet);
        ExecOptions ex = exec;
        ex.progress = [&](long long done, long long total) { bar.update(done, total); };
        Result<IrradianceMap> m = exactIrradianceMap(env->layout, env->image.rgb.data(), *out, norm, xo, ex);
        bar.finish();
        if (!m) return makeError(m.error().code, m.error().message, o.inputs[0]);
        return m;
    };
    std::optional<IrradianceMap> sh_map, exact_map;
    int order = 0;
    if (o.method == "sh" || o.compare) {
        Result<ShCoeffs> r = shRadiance(o, env ? &*env : nullptr, sh ? &*sh : nullptr, rep);
        if (!r) return rep.error(r.error());
        order = r->order;
        Result<IrradianceMap> m = shIrradianceMap(*r, *out, norm, exec);
        if (!m) return rep.error(kExitInput, o.sh_path.empty() ? o.inputs[0] : o.sh_path, m.error().message);
        sh_map = std::move(*m);
    }
    if (o.method == "exact" || o.compare) {
        Result<IrradianceMap> m = exact();
        if (!m) return rep.error(m.error());
        exact_map = std::move(*m);
    }
    if (!o.output.empty()) {
        const IrradianceMap& m = o.method == "exact" ? *exact_map : *sh_map;
        if (Status st = writeMap(set, m, o, o.method, order); !st) return rep.error(st.error());
    }
    if (!o.compare) return commit(kExitOk);
    Result<IrradianceComparison> c = compareIrradiance(*sh_map, *exact_map);
    if (!c) return rep.error(kExitInput, o.inputs[0], c.error().message);
    json meta = {{"input", escapeText(o.inputs[0])},
                 {"a", {{"method", "sh"}, {"order", order}, {"window", o.window}}},
                 {"b", {{"method", "exact"}, {"prefilter", o.prefilter}}},
                 {"layout", layoutName(out->layout)},
                 {"width", out->width},
                 {"height", out->height},
                 {"normalization", o.normalize}};
    return commit(printComparison(*c, meta, o, set, rep));
}

}  // namespace

int main(int argc, char** argv) {
    initProcess();
    Reporter rep("irradiance");
    CLI::App app{"irradiance: irradiance environment maps (SH or exact cosine convolution), and their comparison"};
    Options o;
    app.add_option("input", o.inputs, "environment map (EXR, .hdr, ...); with --compare also two irradiance EXRs A B");
    app.add_option("-o,--output", o.output, "output EXR (with --layout faces: a name with %s)");
    app.add_option("--sh", o.sh_path, "shproject JSON coefficients instead of INPUT ('-' = stdin)");
    app.add_option("--method", o.method, "sh (default) or exact")->check(CLI::IsMember({"sh", "exact"}));
    app.add_option(
        "--layout", o.layout,
        "output layout: latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, faces, angular, mirrorball");
    app.add_option("--latlong-convention", o.convention, "output lat-long convention: gltf (default) or openexr");
    app.add_option("--input-layout", o.input_layout, "input layout (default auto: file attributes, then aspect ratio)");
    app.add_option("--input-latlong-convention", o.input_convention, "input lat-long convention (gltf or openexr)");
    app.add_option("--size", o.size, "output size WxH (default 128x64 lat-long)");
    app.add_option("--face", o.face, "output cube face size (default 32)")->check(CLI::Range(1, 16384));
    app.add_option("--order", o.order, "SH order of the sh method (default 2, or that of --sh)")
        ->check(CLI::Range(0, kMaxShOrder));
    app.add_option("--window", o.window, "SH window: none (default), hann, lanczos, sinc4, auto");
    app.add_option("--window-cutoff", o.window_cutoff, "window cutoff (default order + 1)");
    app.add_option("--normalize", o.normalize, "E (default: white furnace = pi) or E/pi")
        ->check(CLI::IsMember({"E", "E/pi"}));
    app.add_option("--prefilter", o.prefilter, "exact method: downsample by N, bright texels kept")
        ->check(CLI::Range(1, 64));
    app.add_flag("--compare", o.compare,
                 "SH map against the exact one (or two given irradiance EXRs A B): table on stdout");
    app.add_option("--report", o.report, "with --compare: write the comparison as JSON");
    app.add_option("--nonfinite", o.nonfinite, "NaN/Inf pixels: error (default) or zero")
        ->check(CLI::IsMember({"error", "zero"}));
    app.add_option("--max-pixels", o.max_pixels, "refuse larger inputs (default 2^30)")->check(CLI::PositiveNumber);
    app.add_option("--threads", o.threads, "worker threads (0 = all)")->check(CLI::Range(0, 1024));
    addCommonFlags(app, o.quiet);
    app.set_version_flag("--version", "irradiance " PROBE_TOOL_VERSION);
    int code = 0;
    if (!parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    return run(o, rep);
}
