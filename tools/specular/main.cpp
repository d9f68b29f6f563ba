// SPDX-License-Identifier: Apache-2.0
// specular: environment map -> GGX-prefiltered radiance cube mip chain (EXR faces per level),
// and BRDF lookup tables (docs/specular.md). Parses options, calls libprobe, writes atomically.
#include <algorithm>
#include <atomic>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>

#include <nlohmann/json.hpp>

#include <probe/env_input.h>
#include <probe/image_io.h>
#include <probe/ktx2.h>
#include <probe/parallel.h>
#include <probe/specular.h>

#include "cli_common.h"
#include "env_options.h"
#include "ibl_outputs.h"

namespace {

using probe::cli::Reporter;
namespace fs = std::filesystem;
constexpr const char* kGenerator = "specular " PROBE_VERSION;
constexpr const char* kFaceNames[6] = {"px", "nx", "py", "ny", "pz", "nz"};

struct Options {
    probe::cli::EnvFlags env;
    std::string output, out_dir, lut, lut_kind = "ggx", pixel_format = "rgba16f";
    std::string format, inject, level_roughness = "linear";
    int size = 256, levels = 0, lut_size = 128;
    bool quiet = false;
};

// The output format: --format, else from --inject or the -o name (docs/specular.md#output).
enum class OutKind { Exr, Ktx2, Gltf, BabylonEnv };

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::optional<OutKind> outKind(const Options& o) {
    if (o.format == "exr") return OutKind::Exr;
    if (o.format == "ktx2") return OutKind::Ktx2;
    if (o.format == "gltf") return OutKind::Gltf;
    if (o.format == "babylon-env") return OutKind::BabylonEnv;
    if (!o.format.empty()) return std::nullopt;
    if (!o.inject.empty()) return OutKind::Gltf;
    if (endsWith(o.output, ".ktx2")) return OutKind::Ktx2;
    if (endsWith(o.output, ".env")) return OutKind::BabylonEnv;
    return OutKind::Exr;
}

// OUT with %l -> level and %f -> face name (docs/specular.md#output-names).
std::string expandName(const std::string& pattern, int level, int face) {
    std::string out;
    for (size_t k = 0; k < pattern.size(); ++k) {
        if (pattern[k] == '%' && k + 1 < pattern.size() && (pattern[k + 1] == 'l' || pattern[k + 1] == 'f')) {
            out += pattern[k + 1] == 'l' ? std::to_string(level) : std::string(kFaceNames[face]);
            ++k;
        } else {
            out += pattern[k];
        }
    }
    return out;
}

probe::ExrImage rgbExr(int w, int h, const float* rgb) {
    probe::ExrImage im;
    im.width = w, im.height = h;
    im.channel_names = {"R", "G", "B"};
    im.data.assign(3, std::vector<float>(size_t(w) * h));
    for (size_t t = 0; t < size_t(w) * h; ++t)
        for (int c = 0; c < 3; ++c) im.data[size_t(c)][t] = rgb[3 * t + size_t(c)];
    return im;
}

// Writes every level and face of one input into the names of `pattern`, all or nothing.
probe::Result<nlohmann::ordered_json> writeChain(const std::vector<probe::CubeLevel>& chain,
                                                 const std::string& pattern) {
    probe::AtomicFileSet set;
    nlohmann::ordered_json levels = nlohmann::ordered_json::array();
    for (size_t k = 0; k < chain.size(); ++k) {
        const probe::CubeLevel& lv = chain[k];
        nlohmann::ordered_json files = nlohmann::ordered_json::array();
        for (int f = 0; f < 6; ++f) {
            probe::ExrImage im = rgbExr(lv.size, lv.size, lv.face(f));
            im.string_attributes["probe:face"] = kFaceNames[f];
            im.float_attributes["probe:roughness"] = float(lv.roughness);
            im.float_attributes["probe:alpha"] = float(lv.alpha);
            im.float_attributes["probe:level"] = float(k);
            const std::string name = expandName(pattern, int(k), f);
            if (probe::Status st = probe::writeExr(set.add(name), im); !st) {
                probe::Error e = st.error();
                e.path = name;
                return e;
            }
            files.push_back(name);
        }
        levels.push_back(
            {{"level", k}, {"size", lv.size}, {"roughness", lv.roughness}, {"alpha", lv.alpha}, {"files", files}});
    }
    if (probe::Status st = set.commit(); !st) return st.error();
    return levels;
}

// Writes the whole chain as one KTX2 cube with its mip levels (docs/specular.md#ktx2).
probe::Result<nlohmann::ordered_json> writeKtx2(const std::vector<probe::CubeLevel>& chain, const std::string& path,
                                                probe::KtxPixelFormat format) {
    std::vector<probe::KtxCubeLevel> levels;
    std::string rough;
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (size_t k = 0; k < chain.size(); ++k) {
        levels.push_back({chain[k].size, chain[k].rgb});
        rough += (k ? " " : "") + nlohmann::json(chain[k].roughness).dump();
        out.push_back({{"level", k},
                       {"size", chain[k].size},
                       {"roughness", chain[k].roughness},
                       {"alpha", chain[k].alpha},
                       {"files", {path}}});
    }
    auto bytes = probe::encodeKtx2Cube(levels, format,
                                       {{"probe:roughness", rough},
                                        {"probe:alpha", "roughness^2"},
                                        {"probe:prefilter", "GGX, n = v, (n.l) weighted; level k of N: r = k/(N-1)"}});
    if (!bytes) return bytes.error();
    if (probe::Status st = probe::writeTextAtomic(path, std::string(bytes->begin(), bytes->end())); !st)
        return st.error();
    return out;
}

// Writes one input's chain in the chosen format; the glTF and .env outputs also carry the SH of
// the same map (the irradiance of shproject --format gltf).
probe::Result<nlohmann::ordered_json> writeOutputs(const Options& o, OutKind kind,
                                                   const std::vector<probe::CubeLevel>& chain,
                                                   const probe::EnvImage& img, const probe::EnvInputOptions& env,
                                                   const glm::dmat3& transform, const std::string& pattern) {
    if (kind == OutKind::Exr) return writeChain(chain, pattern);
    if (kind == OutKind::Ktx2) return writeKtx2(chain, pattern, *probe::parseKtxPixelFormat(o.pixel_format));
    probe::ProjectOptions po;
    po.order = 2;
    po.nonfinite = env.project.nonfinite;
    po.clamp_max = env.project.clamp_max;
    po.exec.threads = env.read.threads;
    auto sh = probe::projectSh(img.layout, img.rgb.data(), po, transform);
    if (!sh) return sh.error();
    if (kind == OutKind::BabylonEnv) return probe::specular::writeBabylonEnv(chain, *sh, pattern, env.paths);
    // -o DIR/: the folder is made here, after the prefilter, and removed again if nothing was written.
    std::error_code ec;
    const bool made = o.inject.empty() && fs::create_directories(pattern, ec);
    auto out = probe::specular::writeGltfLight(chain, *sh, pattern, o.inject, env.paths, kGenerator);
    if (!out && made) fs::remove(pattern, ec);
    return out;
}

int runOne(const Options& o, probe::EnvInputOptions env, const std::vector<std::string>& paths,
           const std::string& label, const std::string& pattern, const Reporter& rep, int threads, bool progress,
           std::mutex& out_mu) {
    env.paths = paths;
    env.read.threads = threads;
    auto img = probe::readEnvironmentFile(env);
    if (!img) return rep.error(img.error());
    for (const auto& w : img->warnings) rep.warning(label, w);
    probe::SpecularOptions so;
    so.size = o.size;
    so.levels = o.levels;
    so.nonfinite = env.project.nonfinite;
    so.clamp_max = env.project.clamp_max;
    so.transform = img->transform;
    so.exec.threads = threads;
    if (o.level_roughness == "babylon") so.level_alpha = probe::specular::babylonLevelAlphas(o.size);
    std::unique_ptr<probe::cli::Progress> bar;
    if (progress) {
        bar = std::make_unique<probe::cli::Progress>("specular", rep.quiet());
        so.exec.progress = [&](long long d, long long t) { bar->update(d, t); };
    }
    auto chain = probe::prefilterSpecular(img->layout, img->rgb.data(), so);
    if (bar) bar->finish();
    if (!chain) {
        probe::Error e = chain.error();
        if (e.path.empty()) e.path = label;
        return rep.error(e);
    }
    auto levels = writeOutputs(o, *outKind(o), *chain, *img, env, so.transform, pattern);
    if (!levels) return rep.error(levels.error());
    nlohmann::ordered_json doc = {
        {"generator", kGenerator},
        {"input",
         {{"path", label},
          {"layout", probe::layoutName(img->layout.layout)},
          {"width", img->layout.width},
          {"height", img->layout.height},
          {"colorspace", img->colorspace}}},
        {"convention",
         {{"faces", "GL: +X -X +Y -Y +Z -Z, row 0 on top"},
          {"roughness", o.level_roughness == "babylon" ? "Babylon: level 0 alpha = 0, level k alpha = 2^(k/0.8)/size"
                                                       : "level k of N: r = k/(N-1), alpha = r^2"},
          {"distribution", "GGX, n = v, (n.l) weighted"},
          {"workingSpace", env.working_space}}},
        {"size", o.size},
        {"levels", *levels}};
    std::lock_guard<std::mutex> lock(out_mu);
    std::cout << probe::cli::prettyJson(doc) << std::flush;
    if (!std::cout) return rep.error(probe::cli::kExitOutput, "-", "cannot write to standard output");
    return 0;
}

bool isPng(const std::string& name) {
    if (name.size() < 5) return false;
    std::string ext = name.substr(name.size() - 4);
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == ".png";
}

// The LUT as float EXR, or as a 16-bit RGB PNG of round(65535 * clamp(v, 0, 1))
// (docs/specular.md#lookup-tables---lut).
probe::Status writeLutFile(const std::string& path, const probe::BrdfLut& lut) {
    const size_t texels = size_t(lut.size) * lut.size;
    if (isPng(path)) {
        std::vector<uint16_t> px(texels * 3, 0);
        for (size_t t = 0; t < texels; ++t)
            for (size_t c = 0; c < 2; ++c)
                px[3 * t + c] = uint16_t(std::lround(std::clamp(double(lut.rg[2 * t + c]), 0.0, 1.0) * 65535.0));
        auto png = probe::encodePng(lut.size, lut.size, 3, 16, px.data());
        if (!png) {
            probe::Error e = png.error();
            e.path = path;
            return e;
        }
        return probe::writeTextAtomic(path, std::string(png->begin(), png->end()));
    }
    probe::ExrImage im;
    im.width = im.height = lut.size;
    // R and G carry the table; B is 0 so that every RGB reader (and viewer) takes the file.
    im.channel_names = {"R", "G", "B"};
    im.data.assign(3, std::vector<float>(texels, 0.0f));
    for (size_t t = 0; t < texels; ++t) im.data[0][t] = lut.rg[2 * t], im.data[1][t] = lut.rg[2 * t + 1];
    im.string_attributes["probe:lut"] = std::string(probe::brdfLutKindName(lut.kind));
    im.string_attributes["probe:lutAxes"] = "x: n.v = (i + 0.5)/size, y: roughness = (j + 0.5)/size, row 0 first";
    return probe::writeExrAtomic(path, im);
}

int runLut(const Options& o, const Reporter& rep) {
    auto kind = probe::parseBrdfLutKind(o.lut_kind);
    if (!kind) return rep.error(probe::cli::kExitUsage, "", "--lut-kind takes ggx, ggx-multiscatter or charlie");
    // The sheen table exceeds 1 (docs/specular.md#lookup-tables---lut): UNORM16 cannot hold it.
    if (*kind == probe::BrdfLutKind::Charlie && isPng(o.lut))
        return rep.error(probe::cli::kExitUsage, o.lut, "the charlie table exceeds 1 and is written as EXR only");
    probe::ExecOptions exec;
    exec.threads = o.env.threads;
    auto lut = probe::brdfLut(*kind, o.lut_size, exec);
    if (!lut) return rep.error(lut.error());
    if (probe::Status st = writeLutFile(o.lut, *lut); !st) return rep.error(st.error());
    nlohmann::ordered_json doc = {{"generator", kGenerator},
                                  {"lut", {{"path", o.lut}, {"kind", o.lut_kind}, {"size", o.lut_size}}}};
    std::cout << probe::cli::prettyJson(doc) << std::flush;
    return 0;
}

// Usage errors of the output options, before any input is read (docs/specular.md#errors-and-exit-codes).
int checkOutputOptions(Options& o, const Reporter& rep) {
    auto usage = [&](const std::string& msg) { return rep.error(probe::cli::kExitUsage, "", msg); };
    const auto kind = outKind(o);
    if (!kind) return usage("--format takes exr, ktx2, gltf or babylon-env");
    if (!probe::parseKtxPixelFormat(o.pixel_format)) return usage("--pixel-format takes rgba16f, rgba32f or b10g11r11");
    if (o.level_roughness != "linear" && o.level_roughness != "babylon")
        return usage("--level-roughness takes linear or babylon");
    if (*kind == OutKind::BabylonEnv) o.level_roughness = "babylon";
    const int full = int(std::log2(double(o.size)) + 0.5) + 1;
    if (o.level_roughness == "babylon") {
        if (*kind == OutKind::Gltf)
            return usage("EXT_lights_image_based maps its levels evenly to roughness: --level-roughness linear");
        if (o.levels != 0 && o.levels != full)
            return usage("Babylon.js cubes have every level down to 1x1: --levels " + std::to_string(full));
        o.levels = full;
    }
    if (!o.inject.empty() && *kind != OutKind::Gltf) return usage("--inject writes --format gltf");
    if (!o.out_dir.empty() && *kind != OutKind::Exr)
        return usage("--out-dir writes EXR faces; use -o for this --format");
    if ((*kind == OutKind::Gltf || *kind == OutKind::BabylonEnv) && o.output.empty())
        return usage(*kind == OutKind::Gltf ? "--format gltf needs -o DIR/ (or --inject SCENE.gltf -o OUT.gltf)"
                                            : "--format babylon-env needs -o NAME.env");
    if (*kind == OutKind::Gltf && !o.inject.empty() && !endsWith(o.output, ".gltf"))
        return usage("--inject needs -o OUT.gltf");
    std::error_code ec;
    if (*kind == OutKind::Gltf && o.inject.empty() && o.output.back() != '/' && !fs::is_directory(o.output, ec))
        return usage("--format gltf writes a folder: -o DIR/");
    const int levels = o.levels > 0 ? o.levels : probe::defaultSpecularLevels(o.size);
    if (*kind == OutKind::Exr && !o.output.empty() &&
        (o.output.find("%f") == std::string::npos || (levels > 1 && o.output.find("%l") == std::string::npos)))
        return usage(
            "-o needs %f (face) and, for more than one level, %l (level) in the name (e.g. -o env_%l_%f.exr), "
            "or a .ktx2 or .env name");
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    probe::cli::initProcess();
    CLI::App app{"specular: GGX-prefiltered radiance cube mip chains and BRDF lookup tables for image-based lighting"};
    Options o;
    probe::cli::addEnvOptions(app, o.env);
    app.add_option("-o,--output", o.output, "output EXR name with %l (level) and %f (face: px nx py ny pz nz)");
    app.add_option("--out-dir", o.out_dir, "output folder for several inputs (STEM_%l_%f.exr each)");
    app.add_option("--size", o.size, "face size of level 0, a power of two (default 256)");
    app.add_option("--levels", o.levels, "mip levels (default: down to 16x16)");
    app.add_option("--pixel-format", o.pixel_format, "KTX2 output (-o NAME.ktx2): rgba16f, rgba32f or b10g11r11")
        ->check(CLI::IsMember({"rgba16f", "rgba32f", "b10g11r11"}));
    app.add_option("--format", o.format,
                   "exr, ktx2, gltf (-o DIR/: RGBD PNGs + ibl.gltf) or babylon-env (-o NAME.env); default from -o")
        ->check(CLI::IsMember({"exr", "ktx2", "gltf", "babylon-env"}));
    app.add_option("--inject", o.inject, "glTF scene to merge the EXT_lights_image_based light into (-o OUT.gltf)");
    app.add_option("--level-roughness", o.level_roughness,
                   "linear (r = k/(N-1)) or babylon (Babylon.js mip alphas, all levels to 1x1)")
        ->check(CLI::IsMember({"linear", "babylon"}));
    app.add_option("--lut", o.lut, "write the BRDF lookup table to this EXR or 16-bit PNG (no input map)");
    app.add_option("--lut-size", o.lut_size, "LUT size (default 128)");
    app.add_option("--lut-kind", o.lut_kind, "BRDF of the lookup table")
        ->check(CLI::IsMember({"ggx", "ggx-multiscatter", "charlie"}));
    probe::cli::addCommonFlags(app, o.quiet);

    Reporter rep("specular", {{probe::ErrorHint::Negative, probe::cli::kNegativeHint}});
    int code = 0;
    if (!probe::cli::parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    auto usage = [&](const std::string& msg) { return rep.error(probe::cli::kExitUsage, "", msg); };
    if (!o.lut.empty()) {
        if (!o.env.inputs.empty() || !o.env.faces.empty()) return usage("--lut takes no input map");
        return runLut(o, rep);
    }
    probe::EnvInputOptions env;
    if (int c = probe::cli::buildEnvInput(o.env, rep, env)) return c;
    if (probe::Status st = probe::validateSpecularSize(o.size, o.levels); !st) return usage(st.error().message);
    if (o.env.inputs.size() > 1 && o.out_dir.empty()) return usage("several inputs need --out-dir DIR");
    if (!o.out_dir.empty() && !o.output.empty()) return usage("-o and --out-dir are exclusive");
    if (o.out_dir.empty() && o.output.empty()) return usage("no output: give -o NAME_%l_%f.exr or --out-dir DIR");
    if (int c = checkOutputOptions(o, rep)) return c;
    std::mutex out_mu;
    if (!o.env.faces.empty() || o.out_dir.empty()) {
        std::vector<std::string> paths{o.env.faces.empty() ? o.env.inputs[0] : std::string()};
        if (!o.env.faces.empty()) {
            auto faces = probe::cli::expandFaces(o.env.faces);
            if (!faces) return usage(faces.error().message);
            paths = *faces;
        }
        const std::string label = o.env.faces.empty() ? o.env.inputs[0] : o.env.faces;
        const std::string pattern = o.out_dir.empty() ? o.output : (fs::path(o.out_dir) / "faces_%l_%f.exr").string();
        return runOne(o, env, paths, label, pattern, rep, o.env.threads, true, out_mu);
    }
    // Batch: one chain per input, named after its stem; the same stem twice is a usage error.
    std::vector<std::string> patterns;
    if (int c = probe::cli::batchOutputs(o.env.inputs, o.out_dir, "_%l_%f.exr", rep, patterns)) return c;
    std::atomic<int> worst{0};
    // Inputs one after another, each using every thread (the prefilter parallelises well).
    probe::cli::Progress bar("specular", o.quiet);
    for (size_t k = 0; k < o.env.inputs.size(); ++k) {
        const int c =
            runOne(o, env, {o.env.inputs[k]}, o.env.inputs[k], patterns[k], rep, o.env.threads, false, out_mu);
        worst = std::max(worst.load(), c);
        bar.update((long long)k + 1, (long long)o.env.inputs.size());
    }
    bar.finish();
    return worst.load();
}
