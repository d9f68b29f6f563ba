// SPDX-License-Identifier: Apache-2.0
// irradiance: irradiance environment maps from an environment map or from shproject's SH
// coefficients, by SH evaluation or the exact cosine convolution, and their comparison (docs/irradiance.md).
#include <cctype>
#include <cmath>
#include <cstdio>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <unistd.h>

#include "cli_common.h"
#include "completion.h"
#include "env_options.h"
#include <probe/color.h>
#include <probe/env_input.h>
#include <probe/image_io.h>
#include <probe/irradiance.h>
#include <probe/sh.h>
#include <probe/sh_document.h>
#include <probe/sun.h>
#include <probe/sun_irradiance.h>

using namespace probe;
using namespace probe::cli;
using nlohmann::json;

namespace {

struct Options {
    std::vector<std::string> inputs;
    std::string output, sh_path, method = "sh", layout = "latlong", convention = "gltf";
    std::string input_layout = "auto", input_convention, size, window = "none", normalize = "E";
    std::string nonfinite = "error", negative = "keep", report, window_cutoff;
    int face = 0, order = -1, prefilter = 1, threads = 0;
    long long max_pixels = 1LL << 30;
    bool compare = false, quiet = false, extract_sun = false;
    SunOptions sun;
    std::vector<std::string> at;  ///< --at x,y,z (docs/irradiance.md#one-direction-at-a-time)
    bool radiance = false;
};

// SH radiance, and the sun that goes with it (docs/sun.md): the coefficients are then the residual's.
struct Lighting {
    ShCoeffs radiance;
    std::optional<Sun> sun;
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

// The command-line form of the hints libprobe's errors carry (docs/irradiance.md#errors-and-exit-codes).
const HintTable kHints = {
    {ErrorHint::Layout, "; pass --input-layout"},
    {ErrorHint::LayoutSquare, ": pass --input-layout angular or --input-layout mirrorball"},
    {ErrorHint::LatLongConvention, "; pass --input-latlong-convention"},
    {ErrorHint::MaxPixels, "; raise --max-pixels"},
    {ErrorHint::NonfiniteZero, " (use --nonfinite zero to treat them as black)"},
    {ErrorHint::NonfiniteZeroOrClamp, "; use --nonfinite zero to accept them"},
    {ErrorHint::ShDocument, " (expected shproject's --format json output)"},
    {ErrorHint::Negative, kNegativeHint},
};

// The environment input of one file, as shproject reads it (env_input.h): the layout from the
// file unless --input-layout is given, colour converted to the lin_rec709 working space.
EnvInputOptions envOptions(const std::string& path, const Options& o) {
    EnvInputOptions e;
    e.paths = {path};
    if (o.input_layout != "auto") e.layout = parseLayout(o.input_layout);
    if (!o.input_convention.empty()) e.convention = parseConvention(o.input_convention);
    e.read.max_pixels = o.max_pixels;
    e.read.threads = o.threads;
    e.project.order = o.order >= 0 ? o.order : 2;
    e.project.nonfinite = o.nonfinite == "zero" ? NonfinitePolicy::Zero : NonfinitePolicy::Error;
    e.negative = negativePolicy(o.negative);
    e.project.exec.threads = o.threads;
    return e;
}

// Refuses an exact convolution whose memory would exceed the machine's before anything is
// allocated (docs/irradiance.md#memory).
Status checkExactMemory(const EnvLayout& in, const EnvLayout& out, int prefilter, const std::string& path) {
    const double need = double(exactIrradianceBytes(in, out, prefilter));
    const double have = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
    if (!(have > 0.0) || need <= have) return {};
    char text[256];
    std::snprintf(text, sizeof text,
                  "the exact method needs about %.1f GiB for a %dx%d input, more than the %.1f GiB of this machine; "
                  "use --prefilter N (N^2 times less) or --method sh",
                  need / double(1 << 30), in.width, in.height, have / double(1 << 30));
    return makeError(ErrorCode::InputInvalid, text, path);
}

// Reads a whole environment map (for the exact method and for --compare); `out` set = the
// exact method's memory is checked first; not set = an irradiance map of --compare A B, whose
// negative texels (SH ringing) are kept whatever --negative says.
Result<EnvImage> readEnv(const std::string& path, const Options& o, const Reporter& rep, const EnvLayout* out) {
    std::function<Status(const EnvLayout&)> check;
    if (out) check = [&](const EnvLayout& in) { return checkExactMemory(in, *out, o.prefilter, path); };
    EnvInputOptions eo = envOptions(path, o);
    if (!out) eo.negative = NegativePolicy::Keep;
    Result<EnvImage> e = readEnvironmentFile(eo, check);
    if (!e) return e.error();
    for (const auto& w : e->warnings) rep.warning(path, w);
    return e;
}

// Windows the radiance as asked; `prior` is the window the coefficients already carry.
Result<ShCoeffs> windowed(const ShCoeffs& radiance, Window prior, const Options& o) {
    Result<WindowRequest> req = parseWindowRequest(o.window, o.window_cutoff);
    if (!req) return req.error();
    const Window w = req->window;
    if (w != Window::None && prior != Window::None)
        return makeError(ErrorCode::InvalidArgument,
                         "the coefficients are already windowed (convention.window = " +
                             std::string(windowName(prior)) + "); drop --window",
                         o.sh_path);
    return applyWindow(radiance, resolveWindow(radiance, w, req->cutoff));
}

// SH radiance from the --sh document: order cut to --order, then windowed; and its sun.
Result<Lighting> documentRadiance(const Options& o) {
    Result<std::string> text = readTextInput(o.sh_path);
    if (!text) return text.error();
    Result<ShDocument> doc = ShDocument::parse(*text);
    if (!doc) return makeError(doc.error().code, doc.error().message, o.sh_path, doc.error().hint);
    if (!doc->radiance)
        return makeError(ErrorCode::InputInvalid, "no \"radiance\" array", o.sh_path, ErrorHint::ShDocument);
    ShCoeffs radiance = *doc->radiance;
    if (o.order > radiance.order)
        return makeError(ErrorCode::InvalidArgument,
                         "--order " + std::to_string(o.order) + " exceeds the order of the coefficients (" +
                             std::to_string(radiance.order) + ")",
                         o.sh_path);
    if (o.order >= 0 && o.order < radiance.order) {
        radiance.rgb.resize(shCoeffCount(o.order));
        radiance.order = o.order;
    }
    Result<ShCoeffs> w = windowed(radiance, doc->convention.window, o);
    if (!w) return w.error();
    return Lighting{std::move(*w), doc->sun ? doc->sun->sun : std::nullopt};
}

// SH radiance of the input map (of its residual, and its sun, with --extract-sun): projected from
// the map in memory when it is there (--compare), else streamed from the file like shproject; then
// windowed.
Result<Lighting> mapRadiance(const Options& o, const EnvImage* env, const Reporter& rep) {
    EnvInputOptions eo = envOptions(o.inputs[0], o);
    Lighting out;
    if (env) {
        std::optional<SunExtraction> x;
        if (o.extract_sun) {
            Result<SunExtraction> r = extractSun(env->layout, env->rgb.data(), glm::dmat3(1.0), o.sun);
            if (!r) return makeError(r.error().code, r.error().message, o.inputs[0]);
            x = std::move(*r);
            out.sun = x->sun;
            if (!x->sun) rep.note(o.inputs[0], "no sun: " + x->reason);
        }
        Result<ShCoeffs> r = projectSh(env->layout, x ? x->residual.data() : env->rgb.data(), eo.project);
        if (!r) return makeError(r.error().code, r.error().message, o.inputs[0], r.error().hint);
        Result<ShCoeffs> w = windowed(*r, Window::None, o);
        if (!w) return w.error();
        out.radiance = std::move(*w);
        return out;
    }
    if (o.extract_sun) eo.sun = o.sun;
    Result<EnvProjection> p = projectEnvironmentFile(eo);
    if (!p) return p.error();
    for (const auto& w : p->warnings) rep.warning(o.inputs[0], w);
    if (o.extract_sun && !p->sun) rep.note(o.inputs[0], "no sun: " + p->sun_reason);
    Result<ShCoeffs> w = windowed(p->radiance, Window::None, o);
    if (!w) return w.error();
    return Lighting{std::move(*w), p->sun};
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
    j["generator"] = versionString("irradiance");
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
    if (!o.compare && o.output.empty() && o.at.empty()) return rep.error(kExitUsage, "", "-o OUT.exr is required");
    if (!o.at.empty() && o.compare) return rep.error(kExitUsage, "", "--at and --compare exclude each other");
    if (o.radiance && o.at.empty()) return rep.error(kExitUsage, "", "--radiance goes with --at");
    if (o.radiance && o.method != "sh")
        return rep.error(kExitUsage, "", "--radiance is the SH radiance: it goes with the sh method");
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
    if (Result<WindowRequest> w = parseWindowRequest(o.window, o.window_cutoff); !w)
        return rep.error(kExitUsage, "", w.error().message);
    if (o.extract_sun && !o.sh_path.empty())
        return rep.error(kExitUsage, "", "--extract-sun separates the sun of INPUT; an --sh document carries its own");
    if (o.extract_sun && o.method == "exact" && !o.compare)
        return rep.error(kExitUsage, "", "--extract-sun goes with the sh method (or --compare)");
    return kExitOk;
}

// --compare A.exr B.exr: two existing irradiance maps, A against the reference B.
int compareMaps(const Options& o, AtomicFileSet& set, const Reporter& rep) {
    Result<EnvImage> a = readEnv(o.inputs[0], o, rep, nullptr);
    if (!a) return rep.error(a.error());
    Result<EnvImage> b = readEnv(o.inputs[1], o, rep, nullptr);
    if (!b) return rep.error(b.error());
    IrradianceMap ma{a->layout, std::move(a->rgb)}, mb{b->layout, std::move(b->rgb)};
    Result<IrradianceComparison> c = compareIrradiance(ma, mb);
    if (!c) return rep.error(kExitInput, o.inputs[0], c.error().message);
    json meta = {{"a", escapeText(o.inputs[0])},
                 {"b", escapeText(o.inputs[1])},
                 {"layout", layoutName(mb.layout.layout)},
                 {"width", mb.layout.width},
                 {"height", mb.layout.height}};
    return printComparison(*c, meta, o, set, rep);
}

// The exact method's options from the command line.
ExactOptions exactOptions(const Options& o) {
    ExactOptions xo;
    xo.prefilter = o.prefilter;
    xo.nonfinite = o.nonfinite == "zero" ? NonfinitePolicy::Zero : NonfinitePolicy::Error;
    return xo;
}

// The exact map of the input in memory.
Result<IrradianceMap> exactMap(const Options& o, const EnvImage& env, const EnvLayout& out, const Reporter& rep) {
    const ExactOptions xo = exactOptions(o);
    // full resolution beyond the 1024x512 -> 128x64 budget (4.3e9 texel-normal pairs, ~0.35 s)
    const double pairs = double(env.layout.width) * env.layout.height * imageCount(env.layout) * out.width *
                         out.height * imageCount(out) / (double(o.prefilter) * o.prefilter);
    if (pairs > 4.0 * 1024 * 512 * 128 * 64)
        rep.note(o.inputs[0], "exact sum over " + std::to_string((long long)(pairs / 1e9)) +
                                  "e9 texel-normal pairs; --prefilter N is N^2 times faster (docs/irradiance.md)");
    Progress bar("irradiance: exact", o.quiet);
    ExecOptions ex;
    ex.threads = o.threads;
    ex.progress = [&](long long done, long long total) { bar.update(done, total); };
    const IrradianceNormalization norm = *parseNormalization(o.normalize);
    Result<IrradianceMap> m = exactIrradianceMap(env.layout, env.rgb.data(), out, norm, xo, ex);
    bar.finish();
    if (!m) return makeError(m.error().code, m.error().message, o.inputs[0], m.error().hint);
    return m;
}

// "x,y,z": three finite numbers, not all zero, as a unit vector.
std::optional<glm::dvec3> parseDirection(const std::string& text) {
    const std::optional<std::vector<double>> v = parseNumbers(text, ',', 3);
    if (!v) return {};
    const glm::dvec3 d((*v)[0], (*v)[1], (*v)[2]);
    const double len = glm::length(d);
    if (!std::isfinite(len) || !(len > 0.0)) return {};
    return d / len;
}

// --at: E (and with --radiance the SH radiance) at each direction, as JSON
// (docs/irradiance.md#one-direction-at-a-time).
int printDirections(const Options& o, AtomicFileSet& set, const Reporter& rep) {
    std::vector<glm::dvec3> dirs;
    for (const std::string& a : o.at) {
        const std::optional<glm::dvec3> d = parseDirection(a);
        if (!d)
            return rep.error(kExitUsage, "",
                             "--at '" + escapeText(a) + "' is not x,y,z (three finite numbers, not all zero)");
        dirs.push_back(*d);
    }
    const double scale = o.normalize == "E/pi" ? 1.0 / std::numbers::pi : 1.0;
    const std::string source = o.sh_path.empty() ? o.inputs[0] : o.sh_path;
    nlohmann::ordered_json doc = {{"generator", versionString("irradiance")},
                                  {"input", escapeText(source)},
                                  {"method", o.method},
                                  {"normalization", o.normalize}};
    std::vector<glm::dvec3> e, radiance;
    if (o.method == "exact") {
        const EnvLayout one{Layout::LatLong, LatLongConvention::Gltf, 2, 1};
        Result<EnvImage> env = readEnv(o.inputs[0], o, rep, &one);
        if (!env) return rep.error(env.error());
        Result<CosineSamples> samples = cosineSamples(env->layout, env->rgb.data(), exactOptions(o));
        if (!samples) return rep.error(makeError(samples.error().code, samples.error().message, o.inputs[0]));
        ExecOptions ex;
        ex.threads = o.threads;
        e = exactIrradiance(*samples, dirs, ex);
        doc["prefilter"] = o.prefilter;
    } else {
        Result<Lighting> r = o.sh_path.empty() ? mapRadiance(o, nullptr, rep) : documentRadiance(o);
        if (!r) return rep.error(r.error());
        for (const glm::dvec3& n : dirs) {
            e.push_back(shIrradiance(r->radiance, n) + (r->sun ? sunIrradiance(*r->sun, n) : glm::dvec3(0.0)));
            radiance.push_back(evalSh(r->radiance, n));
        }
        doc["order"] = r->radiance.order;
        doc["window"] = o.window;
        doc["sun"] = r->sun.has_value();
    }
    nlohmann::ordered_json list = nlohmann::ordered_json::array();
    for (size_t k = 0; k < dirs.size(); ++k) {
        nlohmann::ordered_json item = {{"at", {dirs[k].x, dirs[k].y, dirs[k].z}},
                                       {"irradiance", {e[k].x * scale, e[k].y * scale, e[k].z * scale}}};
        if (o.radiance) item["radiance"] = {radiance[k].x, radiance[k].y, radiance[k].z};
        list.push_back(std::move(item));
    }
    doc["directions"] = std::move(list);
    const std::string text = prettyJson(doc);
    if (o.output.empty() || o.output == "-") {
        std::cout << text << std::flush;
        return std::cout ? kExitOk : rep.error(kExitOutput, "-", "cannot write to standard output");
    }
    if (Status st = set.addText(o.output, text); !st) return rep.error(st.error());
    return kExitOk;
}

// One irradiance map by --method (or both, compared, with --compare).
int run(const Options& o, const Reporter& rep) {
    if (int c = checkCombinations(o, rep)) return c;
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
    if (o.compare && o.inputs.size() == 2) return commit(compareMaps(o, set, rep));
    if (!o.at.empty()) return commit(printDirections(o, set, rep));

    Result<EnvLayout> out = outputLayout(o);
    if (!out) return rep.error(kExitUsage, "", out.error().message);
    if (Status st = checkOutputRequest(o, *out); !st) return rep.error(st.error());
    if (out->layout == Layout::Faces && !o.output.empty() && o.output.find("%s") == std::string::npos)
        return rep.error(kExitUsage, o.output, "--layout faces writes six files: put %s in -o (px nx py ny pz nz)");

    // The map in memory only where the exact method needs it; the SH method alone streams it.
    std::optional<EnvImage> env;
    if (o.method == "exact" || o.compare) {
        Result<EnvImage> e = readEnv(o.inputs[0], o, rep, &*out);
        if (!e) return rep.error(e.error());
        env = std::move(*e);
    }
    ExecOptions exec;
    exec.threads = o.threads;
    std::optional<IrradianceMap> sh_map, exact_map;
    int order = 0;
    bool sun_added = false;
    if (o.method == "sh" || o.compare) {
        Result<Lighting> r = o.sh_path.empty() ? mapRadiance(o, env ? &*env : nullptr, rep) : documentRadiance(o);
        if (!r) return rep.error(r.error());
        order = r->radiance.order;
        const IrradianceNormalization norm = *parseNormalization(o.normalize);
        Result<IrradianceMap> m = shIrradianceMap(r->radiance, *out, norm, exec);
        if (!m) return rep.error(kExitInput, o.sh_path.empty() ? o.inputs[0] : o.sh_path, m.error().message);
        if (r->sun)
            if (Status st = addSunIrradiance(*m, *r->sun, norm, exec); !st) return rep.error(st.error());
        sh_map = std::move(*m);
        sun_added = r->sun.has_value();
    }
    if (o.method == "exact" || o.compare) {
        Result<IrradianceMap> m = exactMap(o, *env, *out, rep);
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
                 {"a", {{"method", "sh"}, {"order", order}, {"window", o.window}, {"sun", sun_added}}},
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
    Reporter rep("irradiance", kHints);
    CLI::App app{"irradiance: irradiance environment maps (SH or exact cosine convolution), and their comparison"};
    Options o;
    app.add_option("input", o.inputs, "environment map (EXR, .hdr, ...); with --compare also two irradiance EXRs A B");
    app.add_option("-o,--output", o.output, "output EXR (with --layout faces: a name with %s)");
    app.add_option("--sh", o.sh_path, "shproject JSON coefficients instead of INPUT ('-' = stdin)");
    app.add_option("--method", o.method, "sh (default) or exact")->check(CLI::IsMember({"sh", "exact"}));
    app.add_option(
           "--layout", o.layout,
           "output layout: latlong, hcross, vcross, hstrip, vstrip, cube3x2, exrcube, faces, angular, mirrorball")
        ->check(CLI::IsMember({"latlong", "hcross", "vcross", "hstrip", "vstrip", "cube3x2", "exrcube", "faces",
                               "angular", "mirrorball"}));
    app.add_option("--latlong-convention", o.convention, "output lat-long convention: gltf or openexr")
        ->check(CLI::IsMember({"gltf", "openexr"}));
    addInputLayoutOption(app, o.input_layout, "--input-layout");
    addConventionOption(app, o.input_convention, "--input-latlong-convention");
    app.add_option("--size", o.size, "output size WxH (default 128x64 lat-long)");
    app.add_option("--face", o.face, "output cube face size")->check(CLI::Range(1, 16384))->default_str("32");
    app.add_option("--order", o.order, "SH order of the sh method (default: 2, or that of --sh)")
        ->check(CLI::Range(0, kMaxShOrder))
        ->default_str("2");
    addWindowOptions(app, o.window, o.window_cutoff);
    app.add_option("--normalize", o.normalize, "E (default: white furnace = pi) or E/pi")
        ->check(CLI::IsMember({"E", "E/pi"}));
    app.add_option("--prefilter", o.prefilter, "exact method: downsample by N, bright texels kept")
        ->check(CLI::Range(1, 64));
    app.add_flag("--compare", o.compare,
                 "SH map against the exact one (or two given irradiance EXRs A B): table on stdout");
    app.add_option("--report", o.report, "with --compare: write the comparison as JSON");
    addNonfiniteOption(app, o.nonfinite, false);
    addNegativeOption(app, o.negative);
    addMaxPixelsOption(app, o.max_pixels);
    addThreadsOption(app, o.threads);
    auto* extract = app.add_flag("--extract-sun", o.extract_sun,
                                 "sh method: residual SH of INPUT plus its sun as a disc (docs/sun.md)");
    app.add_option("--sun-threshold", o.sun.threshold, "sun region: luminance >= this x the mean (default 100)")
        ->check(CLI::PositiveNumber)
        ->needs(extract);
    app.add_option("--sun-max-radius", o.sun.max_radius_deg, "largest sun radius, degrees (default 5)")
        ->check(CLI::Range(0.001, 45.0))
        ->needs(extract);
    app.add_option("--sun-min-share", o.sun.min_share, "smallest flux share of a sun (default 0.1)")
        ->check(CLI::Range(0.0, 1.0))
        ->needs(extract);
    app.add_option("--at", o.at,
                   "print E at the direction x,y,z (world frame, repeatable) as JSON instead of writing a map")
        ->allow_extra_args(false);
    app.add_flag("--radiance", o.radiance, "with --at and the sh method: also the SH radiance there");
    addCommonFlags(app, o.quiet);
    int code = 0;
    if (!parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    return run(o, rep);
}
