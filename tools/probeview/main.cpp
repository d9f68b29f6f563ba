// SPDX-License-Identifier: Apache-2.0
// probeview: the OSMesa renderer that validates probe's outputs visually (docs/probeview.md).
//   probeview SCENE.gltf --sh SH.json [--shadows PREFIX.json] [--filter F] [--camera C] [--size WxH] [--ev EV] -o OUT
//   probeview --sheet ENV --sh SH.json [--exact IRR.exr] [--panel N] [--ev EV] -o OUT
//   probeview --light-depth PREFIX.json SCENE.gltf -o DIR
//   probeview --specular CUBE.ktx2 --lut LUT.exr [--sh SH.json] [--panel N] [--ev EV] -o OUT
//   probeview SCENE.gltf --sh SH.json --specular CUBE.ktx2 --lut LUT.exr [view options] -o OUT
#include <cmath>
#include <filesystem>
#include <iostream>
#include <map>

#include <probe/env_input.h>
#include <probe/gltf_scene.h>
#include <probe/image_io.h>

#include "cli_common.h"
#include "env_options.h"
#include "image_out.h"
#include "osmesa_context.h"
#include "scene_render.h"
#include "sheet.h"
#include "sh_lighting.h"
#include "shadow_set.h"
#include "specular_sheet.h"

namespace {

using namespace probe;
using namespace probe::view;

struct Options {
    std::string scene, sh, shadows, camera, size = "1280x720", filter = "pcf3", output;
    std::string sheet_env, exact, light_depth, specular, lut, negative = "keep";
    std::vector<double> view_from = {1.0, 0.8, 1.4};
    std::optional<double> ev;
    int panel = 256;
    double crease = 40.0;
    bool gl_info = false, quiet = false, no_exact = false;
};

Result<ShLighting> loadSh(const std::string& path) {
    auto text = cli::readTextInput(path);
    if (!text) return text.error();
    return parseShLighting(*text, path);
}

// The command-line form of the hints libprobe's errors carry (docs/probeview.md#errors-and-exit-codes).
const cli::HintTable kHints = {
    {ErrorHint::ShDocument, " (expected shproject's JSON output, docs/shproject.md)"},
    {ErrorHint::ShadowSidecar, " (expected shadowbake's JSON sidecar, docs/shadowbake.md)"},
    {ErrorHint::Negative, cli::kNegativeHint},
};

// An environment map as shproject reads it (env_input.h): layout detected from the file, colour
// converted to the lin_rec709 working space.
Result<std::pair<Image, EnvLayout>> loadEnv(const std::string& path, const cli::Reporter& rep,
                                            NegativePolicy negative = NegativePolicy::Keep) {
    EnvInputOptions eo;
    eo.paths = {path};
    eo.negative = negative;
    auto env = readEnvironmentFile(eo);
    if (!env) return env.error();
    for (const auto& w : env->warnings) rep.warning(path, w);
    Image img{env->layout.width, env->layout.height, std::move(env->rgb), env->info};
    return std::make_pair(std::move(img), env->layout);
}

int runSheet(const Options& o, const cli::Reporter& rep) {
    if (o.sh.empty()) return rep.error(cli::kExitUsage, "", "--sheet needs --sh SH.json (see --help)");
    if (auto k = outputKind(o.output); !k) return rep.error(k.error());
    auto sh = loadSh(o.sh);
    if (!sh) return rep.error(sh.error());
    auto env = loadEnv(o.sheet_env, rep, cli::negativePolicy(o.negative));
    if (!env) return rep.error(env.error());
    std::optional<std::pair<Image, EnvLayout>> exact;
    if (!o.exact.empty()) {
        auto e = loadEnv(o.exact, rep);
        if (!e) return rep.error(e.error());
        exact = std::move(*e);
    }
    auto ctx = OsMesaContext::create();
    if (!ctx) return rep.error(ctx.error());
    SheetOptions so;
    so.panel = o.panel;
    so.ev = o.ev;
    so.compute_exact = !o.no_exact;
    cli::Progress bar("probeview: exact", o.quiet);
    so.exec.progress = [&](long long done, long long total) { bar.update(done, total); };
    SheetStats stats;
    auto img = renderSheet(env->first, env->second, *sh, exact ? &exact->first : nullptr,
                           exact ? &exact->second : nullptr, so, stats);
    bar.finish();
    if (!img) return rep.error(img.error());
    Status st = writeRendered(o.output, *img, stats.ev, {{"probe:generator", "probeview --sheet"}},
                              {o.sheet_env, o.sh, o.exact});
    if (!st) return rep.error(st.error());
    if (stats.pixels > 0) rep.note(o.output, sheetNote(stats));
    return cli::kExitOk;
}

int runSpecular(const Options& o, const cli::Reporter& rep) {
    if (auto k = outputKind(o.output); !k) return rep.error(k.error());
    std::optional<ShLighting> sh;
    if (!o.sh.empty()) {
        auto l = loadSh(o.sh);
        if (!l) return rep.error(l.error());
        sh = std::move(*l);
    }
    auto files = loadIblFiles(o.specular, o.lut);
    if (!files) return rep.error(files.error());
    auto ctx = OsMesaContext::create();
    if (!ctx) return rep.error(ctx.error());
    auto ibl = IblTextures::create(files->cube.levels, files->lut);
    if (!ibl) return rep.error(ibl.error());
    SpecularSheetOptions so;
    so.panel = o.panel;
    so.ev = o.ev;
    double ev = 0.0;
    auto img = renderSpecularSheet(*ibl, sh ? &*sh : nullptr, so, ev);
    if (!img) return rep.error(img.error());
    Status st =
        writeRendered(o.output, *img, ev, {{"probe:generator", "probeview --specular"}}, {o.specular, o.lut, o.sh});
    if (!st) return rep.error(st.error());
    return cli::kExitOk;
}

int runLightDepth(const Options& o, const cli::Reporter& rep) {
    if (o.scene.empty()) return rep.error(cli::kExitUsage, "", "--light-depth needs the SCENE.gltf (see --help)");
    if (o.output == "-") return rep.error(cli::kExitUsage, "-", "--light-depth writes a folder of EXRs, not a stream");
    auto text = cli::readTextInput(o.light_depth);
    if (!text) return rep.error(text.error());
    auto lights = parseShadowJson(*text, o.light_depth);
    if (!lights) return rep.error(lights.error());
    auto scene = loadGltfScene(o.scene);
    if (!scene) return rep.error(scene.error());
    auto ctx = OsMesaContext::create();
    if (!ctx) return rep.error(ctx.error());
    std::error_code ec;
    std::filesystem::create_directories(o.output, ec);
    if (ec) return rep.error(cli::kExitOutput, o.output, "cannot create the output folder (" + ec.message() + ")");
    AtomicFileSet files;
    files.setInputs(scene->files_read);
    files.setInputs({o.light_depth});
    for (const auto& l : *lights)
        for (const auto& m : l.maps) {
            auto z = renderLightDepth(*scene, m);
            if (!z) return rep.error(z.error());
            ExrImage exr;
            exr.width = m.width;
            exr.height = m.height;
            exr.channel_names = {"Z"};
            exr.data = {std::move(*z)};
            exr.string_attributes["probe:generator"] = "probeview --light-depth";
            std::string target = (std::filesystem::path(o.output) / m.file_name).string();
            Status st = files.addExr(target, exr);
            if (!st) return rep.error(st.error());
        }
    Status st = files.commit();
    if (!st) return rep.error(st.error());
    return cli::kExitOk;
}

int runView(const Options& o, const cli::Reporter& rep) {
    if (o.sh.empty()) return rep.error(cli::kExitUsage, "", "rendering a scene needs --sh SH.json (see --help)");
    if (auto k = outputKind(o.output); !k) return rep.error(k.error());
    int w = 0, h = 0;
    if (std::sscanf(o.size.c_str(), "%dx%d", &w, &h) != 2 || w <= 0 || h <= 0 || w > 16384 || h > 16384)
        return rep.error(cli::kExitUsage, "", "--size must be WxH, e.g. 1280x720 (each 1..16384)");
    static const std::map<std::string, ShadowFilter> kFilters = {{"hard", ShadowFilter::Hard},
                                                                 {"pcf3", ShadowFilter::Pcf3},
                                                                 {"pcf5", ShadowFilter::Pcf5},
                                                                 {"poisson", ShadowFilter::Poisson}};
    auto f = kFilters.find(o.filter);
    if (f == kFilters.end()) return rep.error(cli::kExitUsage, "", "--filter must be hard, pcf3, pcf5 or poisson");
    auto sh = loadSh(o.sh);
    if (!sh) return rep.error(sh.error());
    auto scene = loadGltfScene(o.scene);
    if (!scene) return rep.error(scene.error());
    std::vector<ShadeLight> lights;
    if (!o.shadows.empty()) {
        auto text = cli::readTextInput(o.shadows);
        if (!text) return rep.error(text.error());
        auto l = parseShadowJson(*text, o.shadows);
        if (!l) return rep.error(l.error());
        Status st = loadShadowMaps(*l);
        if (!st) return rep.error(st.error());
        lights = std::move(*l);
    } else {
        lights = sceneLights(*scene);
    }
    auto cam = chooseCamera(*scene, o.camera, w, h, glm::dvec3(o.view_from[0], o.view_from[1], o.view_from[2]));
    if (!cam) return rep.error(cam.error());
    std::optional<IblFiles> files;
    if (!o.specular.empty()) {
        auto loaded = loadIblFiles(o.specular, o.lut);
        if (!loaded) return rep.error(loaded.error());
        files = std::move(*loaded);
    }
    auto ctx = OsMesaContext::create();
    if (!ctx) return rep.error(ctx.error());
    std::optional<IblTextures> ibl;
    if (files) {
        auto t = IblTextures::create(files->cube.levels, files->lut);
        if (!t) return rep.error(t.error());
        ibl.emplace(std::move(*t));
    }
    ViewOptions vo;
    vo.ibl = ibl ? &*ibl : nullptr;
    vo.width = w;
    vo.height = h;
    vo.filter = f->second;
    vo.crease_deg = o.crease;
    auto img = renderView(*scene, baseColors(*scene), *sh, lights, *cam, vo);
    if (!img) return rep.error(img.error());
    Status st = writeRendered(o.output, img->radiance, o.ev.value_or(0.0),
                              {{"probe:generator", "probeview"}, {"probe:camera", cam->description}},
                              {o.scene, o.sh, o.shadows, o.specular, o.lut});
    if (!st) return rep.error(st.error());
    return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    cli::initProcess();
    cli::Reporter rep("probeview", kHints);
    CLI::App app{"probeview: render SH lighting and shadow maps with OSMesa"};
    Options o;
    app.add_option("scene", o.scene, "glTF scene (.gltf/.glb)");
    app.add_option("--sh", o.sh, "shproject JSON (its \"matrices\")");
    app.add_option("--shadows", o.shadows, "shadowbake's OUT_PREFIX.json (lights and maps)");
    app.add_option("--filter", o.filter, "shadow filter")->check(CLI::IsMember({"hard", "pcf3", "pcf5", "poisson"}));
    app.add_option("--camera", o.camera,
                   "glTF camera name or index, or auto (default: the first camera, else auto-framed)");
    app.add_option("--view-from", o.view_from,
                   "auto-framed camera: direction from the scene centre (default 1,0.8,1.4)")
        ->delimiter(',')
        ->expected(3);
    app.add_option("--crease", o.crease,
                   "smooth normals across edges below this angle in degrees (0 = flat; default 40)")
        ->check(CLI::Range(0.0, 180.0));
    app.add_option("--size", o.size, "image size WxH (default 1280x720)");
    app.add_option("--ev", o.ev, "PNG exposure: values are multiplied by 2^EV before the tone map");
    app.add_option("--sheet", o.sheet_env, "make a comparison sheet of this environment map");
    app.add_option("--exact", o.exact, "with --sheet: the exact irradiance map (irradiance --method exact)");
    app.add_flag("--no-exact", o.no_exact, "with --sheet and no --exact: do not compute the exact irradiance");
    cli::addNegativeOption(app, o.negative);
    app.add_option("--panel", o.panel, "with --sheet or --specular: sphere panel size in pixels (default 256)")
        ->check(CLI::Range(64, 2048));
    app.add_option("--specular", o.specular,
                   "split-sum IBL from this prefiltered radiance cube (specular's KTX2): a sheet of spheres, or with "
                   "a scene its metallic-roughness materials");
    app.add_option("--lut", o.lut, "with --specular: the BRDF table (specular --lut, kind ggx)");
    app.add_option("--light-depth", o.light_depth, "render every light view of this shadowbake JSON into DIR");
    app.add_option("-o,--output", o.output,
                   "output .png (tone-mapped), .exr (linear) or - (PNG on stdout); a folder for --light-depth");
    app.add_flag("--gl-info", o.gl_info, "print the OpenGL version and renderer and exit");
    cli::addCommonFlags(app, o.quiet);
    int code = 0;
    if (!cli::parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    if (o.ev && !std::isfinite(*o.ev)) return rep.error(cli::kExitUsage, "", "--ev must be a finite number");
    if (o.gl_info) {
        auto ctx = OsMesaContext::create();
        if (!ctx) return rep.error(ctx.error());
        std::cout << (*ctx)->version() << "\n" << (*ctx)->renderer() << "\n" << (*ctx)->glslVersion() << "\n";
        return cli::kExitOk;
    }
    int modes = int(!o.sheet_env.empty()) + int(!o.light_depth.empty()) + int(!o.specular.empty());
    if (modes > 1)
        return rep.error(cli::kExitUsage, "", "--sheet, --light-depth and --specular cannot be used together");
    if (!o.lut.empty() && o.specular.empty())
        return rep.error(cli::kExitUsage, "", "--lut is for --specular CUBE.ktx2 (see --help)");
    if (!o.specular.empty() && o.lut.empty())
        return rep.error(cli::kExitUsage, "", "--specular needs --lut LUT.exr (see --help)");
    if (o.output.empty()) return rep.error(cli::kExitUsage, "", "no output: give -o FILE (see --help)");
    if (!o.sheet_env.empty()) {
        if (!o.scene.empty()) return rep.error(cli::kExitUsage, o.scene, "--sheet takes no scene");
        return runSheet(o, rep);
    }
    if (!o.light_depth.empty()) return runLightDepth(o, rep);
    if (!o.specular.empty() && o.scene.empty()) return runSpecular(o, rep);
    if (o.scene.empty())
        return rep.error(cli::kExitUsage, "",
                         "no scene: give SCENE.gltf, --sheet ENV or --light-depth JSON (see --help)");
    return runView(o, rep);
}
