// SPDX-License-Identifier: Apache-2.0
// shadowbake: light-space shadow maps for glTF 2.0 scenes (docs/shadowbake.md). Parses options, loads the
// scene, calls probe::bakeShadows, writes every output through one AtomicFileSet (maps, then
// the depfile, then the JSON sidecar), and exits with the exit codes of
// docs/conventions.md#input-errors-exit-codes-and-limits.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "cli_common.h"
#include "depfile.h"
#include "env_options.h"

#include <probe/gltf_scene.h>
#include <probe/image_io.h>
#include <probe/shadow_bake.h>
#include <probe/sh_document.h>

namespace {

using namespace probe;
using namespace probe::cli;
namespace fs = std::filesystem;

// The command-line form of the hints libprobe's errors carry (docs/shadowbake.md#errors-and-exit-codes).
constexpr const char* kGiveLight =
    "give one with --sun DX,DY,DZ, --sun-to DX,DY,DZ, --spot X,Y,Z:DX,DY,DZ:OUTER_DEG or --point X,Y,Z";
const HintTable kHints = {
    {ErrorHint::SceneIndex, "; choose one with --scene"},
    {ErrorHint::Light, std::string("; ") + kGiveLight},
    {ErrorHint::LightNotFound, std::string("; choose one with --light, or ") + kGiveLight},
};

struct Options {
    std::string input, prefix, light = "all", sun, sun_to, sun_from, spot, point, color, camera, cull = "none",
                               blend = "opaque", moments = "none", compression = "zip", planar, depfile, confine,
                               manifest;
    int size = 2048, scene = -1, cascades = 0, threads = 0;
    long long max_pixels = GltfLoadOptions{}.max_texture_pixels;
    double split_lambda = 0.5, aspect = 1.777, moments_blur = 1.0, esm_exponent = 80.0;
    double intensity = -1.0;  ///< --intensity; negative: not given
    bool quiet = false, print_outputs = false;
};

// --compression: the codecs that keep depth bit for bit (docs/shadowbake.md#compression). The
// description "{none,rle,...}" is what --help and the completion list (completion.h).
CLI::Validator compressionCheck() {
    std::vector<std::string> valid;
    for (std::string_view n : kExrCompressionNames)
        if (losslessOnDepth(*parseExrCompression(n))) valid.emplace_back(n);
    std::string list, braces;
    for (const std::string& v : valid) {
        list += (list.empty() ? "" : ", ") + v;
        braces += (braces.empty() ? "" : ",") + v;
    }
    return CLI::Validator(
        [list](std::string& name) -> std::string {
            const auto c = parseExrCompression(name);
            if (c && losslessOnDepth(*c)) return {};
            return (c ? name + " is lossy on float depth" : "'" + name + "' is not an EXR compression") +
                   "; choose one of " + list;
        },
        "{" + braces + "}");
}

// The JSON sidecar: --manifest, else PREFIX.json.
std::string jsonPath(const Options& opt) { return opt.manifest.empty() ? opt.prefix + ".json" : opt.manifest; }

// --print-outputs (docs/shadowbake.md#outputs): the files a run would write, one per line, maps
// first, without rendering. A name with a newline cannot be listed that way: usage error.
int printOutputs(const Scene& scene, const BakeOptions& bo, const Options& opt, const Reporter& rep) {
    auto lights = selectLights(scene, bo);
    if (!lights) return rep.error(lights.error());
    auto plans = planShadowMaps(scene, *lights, bo);
    if (!plans) return rep.error(plans.error());
    std::vector<std::string> files;
    for (const MapPlan& m : *plans) files.push_back(m.file);
    if (!opt.depfile.empty()) files.push_back(opt.depfile);
    files.push_back(jsonPath(opt));
    std::string text;
    for (const std::string& f : files) {
        if (f.find('\n') != std::string::npos)
            return rep.error(kExitUsage, f, "--print-outputs cannot list a file name containing a newline");
        text += f + "\n";
    }
    std::fputs(text.c_str(), stdout);
    return kExitOk;
}

// The sun of shproject's --extract-sun document (docs/sun.md#json): a directional light with its
// colour and intensity. Exit 2 with one line when the document is bad or has no sun.
int sunFromDocument(const std::string& path, const Reporter& rep, SceneLight& light) {
    Result<std::string> text = readTextInput(path);
    if (!text) return rep.error(text.error());
    Result<ShDocument> doc = ShDocument::parse(*text);
    if (!doc) return rep.error(makeError(doc.error().code, doc.error().message, path));
    if (!doc->sun) return rep.error(kExitInput, path, "has no \"sun\" member (made by shproject --extract-sun?)");
    if (!doc->sun->sun)
        return rep.error(kExitInput, path,
                         "has no sun" + (doc->sun->reason.empty() ? std::string() : ": " + doc->sun->reason));
    const Sun& sun = *doc->sun->sun;
    light = commandLineLight(LightKind::Directional, glm::dvec3(0.0), sun.direction());
    light.color = sun.color();
    light.intensity = sun.intensity();
    return kExitOk;
}

// The command-line light (--sun, --sun-to, --sun-from, --spot, --point) with --intensity and --color.
int commandLight(const Options& opt, const Reporter& rep, BakeOptions& bo) {
    int given = !opt.sun.empty() + !opt.sun_to.empty() + !opt.sun_from.empty() + !opt.spot.empty() + !opt.point.empty();
    if (given > 1)
        return rep.error(kExitUsage, "", "at most one of --sun, --sun-to, --sun-from, --spot, --point may be given");
    if (given == 0 && (opt.intensity >= 0.0 || !opt.color.empty()))
        return rep.error(kExitUsage, "", "--intensity and --color apply to a command-line light (--sun, --spot, ...)");
    auto bad = [&](const char* o, const char* form) {
        return rep.error(kExitUsage, "", std::string(o) + " expects " + form + " (see --help)");
    };
    if (!opt.sun_from.empty()) {
        SceneLight l;
        if (int c = sunFromDocument(opt.sun_from, rep, l)) return c;
        bo.cli_light = l;
    } else if (!opt.sun.empty() || !opt.sun_to.empty()) {
        auto v = parseNumbers(opt.sun.empty() ? opt.sun_to : opt.sun, ',', 3);
        glm::dvec3 d = v ? glm::dvec3((*v)[0], (*v)[1], (*v)[2]) : glm::dvec3(0.0);
        if (!v || glm::length(d) == 0.0)
            return bad(opt.sun.empty() ? "--sun-to" : "--sun", "a non-zero direction DX,DY,DZ");
        d = glm::normalize(d);
        bo.cli_light = commandLineLight(LightKind::Directional, glm::dvec3(0.0), opt.sun.empty() ? -d : d);
    } else if (!opt.spot.empty()) {
        auto colon1 = opt.spot.find(':'), colon2 = opt.spot.rfind(':');
        std::optional<std::vector<double>> p, d, a;
        if (colon1 != std::string::npos && colon2 != colon1) {
            p = parseNumbers(opt.spot.substr(0, colon1), ',', 3);
            d = parseNumbers(opt.spot.substr(colon1 + 1, colon2 - colon1 - 1), ',', 3);
            a = parseNumbers(opt.spot.substr(colon2 + 1), ',', 1);
        }
        if (!p || !d || !a || (*a)[0] <= 0.0 || (*a)[0] > 90.0 ||
            glm::length(glm::dvec3((*d)[0], (*d)[1], (*d)[2])) == 0.0)
            return bad("--spot", "X,Y,Z:DX,DY,DZ:OUTER_DEG with 0 < OUTER_DEG <= 90");
        bo.cli_light =
            commandLineLight(LightKind::Spot, glm::dvec3((*p)[0], (*p)[1], (*p)[2]),
                             glm::dvec3((*d)[0], (*d)[1], (*d)[2]), (*a)[0] * 3.14159265358979323846 / 180.0);
    } else if (!opt.point.empty()) {
        auto p = parseNumbers(opt.point, ',', 3);
        if (!p) return bad("--point", "X,Y,Z");
        bo.cli_light = commandLineLight(LightKind::Point, glm::dvec3((*p)[0], (*p)[1], (*p)[2]), glm::dvec3(0, 0, -1));
    }
    if (!opt.color.empty()) {
        auto c = parseNumbers(opt.color, ',', 3);
        if (!c || (*c)[0] < 0.0 || (*c)[1] < 0.0 || (*c)[2] < 0.0) return bad("--color", "R,G,B with values >= 0");
        bo.cli_light->color = glm::dvec3((*c)[0], (*c)[1], (*c)[2]);
    }
    if (opt.intensity >= 0.0) bo.cli_light->intensity = opt.intensity;
    return kExitOk;
}

int run(const Options& opt, const Reporter& rep) {
    BakeOptions bo;
    if (int c = commandLight(opt, rep, bo)) return c;
    auto bad = [&](const char* o, const char* form) {
        return rep.error(kExitUsage, "", std::string(o) + " expects " + form + " (see --help)");
    };
    if (!opt.planar.empty()) {
        auto p = parseNumbers(opt.planar, ',', 4);
        if (!p || glm::length(glm::dvec3((*p)[0], (*p)[1], (*p)[2])) == 0.0)
            return bad("--planar", "a plane A,B,C,D with (A,B,C) != 0");
        bo.planar = glm::dvec4((*p)[0], (*p)[1], (*p)[2], (*p)[3]);
    }
    // the sidecar names its maps by file name only, so it must sit beside them
    const auto folder = [](const std::string& p) { return fs::absolute(p).lexically_normal().parent_path(); };
    if (!opt.manifest.empty() && folder(opt.manifest) != folder(opt.prefix))
        return rep.error(kExitUsage, opt.manifest, "--manifest must be in the folder of the output prefix");
    if (opt.cascades > 0 && opt.camera.empty())
        return rep.error(kExitUsage, "", "--cascades needs --camera NAME|INDEX");
    bo.size = opt.size;
    bo.light = opt.light;
    bo.camera = opt.camera;
    bo.cascades = opt.cascades;
    bo.split_lambda = opt.split_lambda;
    bo.aspect = opt.aspect;
    bo.cull = opt.cull == "back" ? CullMode::Back : opt.cull == "front" ? CullMode::Front : CullMode::None;
    bo.moments = opt.moments == "vsm" ? MomentsMode::Vsm : opt.moments == "esm" ? MomentsMode::Esm : MomentsMode::None;
    bo.moments_blur = opt.moments_blur;
    bo.compression = parseExrCompression(opt.compression).value_or(ExrCompression::Zip);  // checked by the parser
    bo.esm_exponent = opt.esm_exponent;
    bo.prefix = opt.prefix;
    auto slash = opt.input.find_last_of('/');
    // The sidecar is JSON: the scene name in escapeText() form; the map names it lists come from
    // the prefix, which must therefore be UTF-8 (docs/reliability.md#messages).
    bo.scene_name = escapeText(slash == std::string::npos ? opt.input : opt.input.substr(slash + 1));
    if (!isUtf8(opt.prefix))
        return rep.error(kExitUsage, opt.prefix, "the output prefix must be UTF-8 (the JSON sidecar names the maps)");
    // Per map: the depth raster and the EXR planes (depth, and two moments for VSM/ESM).
    const int planes = 1 + (bo.moments != MomentsMode::None ? 2 : 0);
    if (Status st =
            checkMemory(double(opt.size) * opt.size * 4.0 * (1 + 2 * planes), "--size " + std::to_string(opt.size));
        !st)
        return rep.error(st.error());

    // scene
    GltfLoadOptions lo;
    lo.scene = opt.scene;
    lo.skip_blend = opt.blend == "skip";
    lo.color_textures = false;  // only the alpha of MASK materials is used
    lo.max_texture_pixels = opt.max_pixels;
    lo.confine_to = opt.confine;
    if (Status st = checkRegularFile(opt.input); !st) return rep.error(st.error());
    auto scene = loadGltfScene(opt.input, lo);
    if (!scene) return rep.error(scene.error());
    for (const std::string& n : scene->notes) rep.note(opt.input, n);
    if (opt.print_outputs) return printOutputs(*scene, bo, opt, rep);
    // the depfile's text before any work: a name it cannot spell is refused, nothing is written
    std::string dep_text, dep_bad, dep_why;
    const std::string json_path = jsonPath(opt);
    if (!opt.depfile.empty()) {
        auto text = depfileText(json_path, scene->files_read, dep_bad, dep_why);
        if (!text)
            return rep.error(dep_bad == json_path ? kExitUsage : kExitInput, printablePath(dep_bad),
                             "cannot be named in --depfile: " + dep_why);
        dep_text = *text;
    }

    // bake, writing every map to a temporary of one set
    AtomicFileSet files;
    std::vector<std::string> inputs = scene->files_read;
    inputs.push_back(opt.input);
    files.setInputs(inputs);
    Progress progress("shadowbake", opt.quiet);
    ExecOptions exec;
    exec.threads = opt.threads;
    exec.progress = [&](long long d, long long t) { progress.update(d, t); };
    auto sidecar = bakeShadows(
        *scene, bo, exec, [&](const MapPlan& m, const ExrImage& img) -> Status { return files.addExr(m.file, img); });
    progress.finish();
    if (!sidecar) return rep.error(sidecar.error());
    sidecar->generator = versionString("shadowbake");
    auto writeText = [&](const std::string& target, const std::string& text) { return files.addText(target, text); };
    if (!opt.depfile.empty()) {
        Status s = writeText(opt.depfile, dep_text);
        if (!s) return rep.error(s.error());
    }
    Status s = writeText(json_path, sidecar->toText());
    if (!s) return rep.error(s.error());
    s = files.commit();
    if (!s) return rep.error(s.error());
    return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    initProcess();
    CLI::App app{"shadowbake: light-space shadow maps (float EXR + JSON) for glTF 2.0 scenes"};
    Options opt;
    app.add_option("scene", opt.input, "glTF scene (.gltf or .glb)")->required();
    app.add_option("-o,--output", opt.prefix,
                   "output prefix: PREFIX.json and PREFIX_<light>_n<node>[_f<face>|_c<cascade>].exr")
        ->required();
    app.add_option("--light", opt.light, "scene light: NAME, KHR_lights_punctual INDEX, or all")->capture_default_str();
    app.add_option("--size", opt.size, "map size N (N x N per map, face and cascade)")
        ->check(CLI::Range(1, 32768))
        ->capture_default_str();
    app.add_option("--scene", opt.scene, "glTF scene index (default: the file's default scene)")
        ->check(CLI::NonNegativeNumber)
        ->default_str("default");
    app.add_option("--sun", opt.sun, "directional light travelling along DX,DY,DZ");
    app.add_option("--sun-to", opt.sun_to, "directional light, DX,DY,DZ points toward the sun");
    app.add_option("--sun-from", opt.sun_from,
                   "directional light of the sun in shproject --extract-sun's JSON (direction, colour, intensity)");
    app.add_option("--spot", opt.spot, "spot light X,Y,Z:DX,DY,DZ:OUTER_DEG");
    app.add_option("--point", opt.point, "point light X,Y,Z");
    app.add_option("--intensity", opt.intensity,
                   "intensity of the command-line light (default 1; --sun-from: the sun's)")
        ->check(CLI::NonNegativeNumber)
        ->default_str("1");
    app.add_option("--color", opt.color,
                   "colour R,G,B of the command-line light (default 1,1,1; --sun-from: the sun's)");
    app.add_option("--camera", opt.camera, "glTF camera NAME or INDEX for cascades");
    app.add_option("--cascades", opt.cascades, "number of cascades (needs --camera)")->check(CLI::Range(1, 16));
    app.add_option("--split-lambda", opt.split_lambda, "practical split weight (0 uniform, 1 logarithmic)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    app.add_option("--aspect", opt.aspect, "aspect ratio for cameras without aspectRatio")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    app.add_option("--cull", opt.cull, "face culling")
        ->check(CLI::IsMember({"none", "back", "front"}))
        ->capture_default_str();
    app.add_option("--blend", opt.blend, "alphaMode BLEND: opaque casts, skip does not")
        ->check(CLI::IsMember({"opaque", "skip"}))
        ->capture_default_str();
    app.add_option("--moments", opt.moments, "extra moment channels")
        ->check(CLI::IsMember({"none", "vsm", "esm"}))
        ->capture_default_str();
    app.add_option("--compression", opt.compression, "EXR compression of the maps (lossless codecs)")
        ->check(compressionCheck())
        ->capture_default_str();
    app.add_option("--moments-blur", opt.moments_blur, "VSM Gaussian sigma in texels")
        ->check(CLI::Range(0.0, 64.0))
        ->capture_default_str();
    app.add_option("--esm-exponent", opt.esm_exponent, "ESM exponent c (at most 88)")
        ->check(CLI::Range(0.001, 88.0))
        ->capture_default_str();
    app.add_option("--planar", opt.planar, "plane A,B,C,D for planar projection-shadow matrices");
    app.add_option("--depfile", opt.depfile, "write a depfile for make and Ninja (OUT_PREFIX.json: inputs)");
    addMaxPixelsOption(app, opt.max_pixels);
    app.add_option("--confine", opt.confine, "read buffers and images only from inside directory DIR")
        ->type_name("DIR");
    app.add_option("--manifest", opt.manifest, "write the JSON sidecar to FILE instead of OUT_PREFIX.json");
    app.add_flag("--print-outputs", opt.print_outputs, "list the files a run would write, one per line, and exit");
    addThreadsOption(app, opt.threads);
    addCommonFlags(app, opt.quiet);
    Reporter rep("shadowbake", kHints);
    int code = 0;
    if (!parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(opt.quiet);
    return run(opt, rep);
}
