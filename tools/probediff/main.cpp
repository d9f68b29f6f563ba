// SPDX-License-Identifier: Apache-2.0
// probediff: semantic comparison of two outputs of probe's tools (docs/probediff.md). Reads both
// files, checks that they are of one kind and convention, calls libprobe's diff functions,
// prints the report (one line, or JSON with --json) and exits 0 (within tolerance), 5 (differs),
// 1 (usage) or 2 (unreadable, different kinds or conventions).
#include <iostream>
#include <optional>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include <probe/diff.h>

#include "cli_common.h"
#include "inputs.h"
#include "report.h"

namespace {

using namespace probe;
using namespace probe::cli;
using namespace probe::diff_tool;
using nlohmann::ordered_json;

struct Options {
    std::string a, b;
    std::optional<double> tol, tol_e, tol_depth;
    double min_agree = DiffTolerances{}.min_agree;
    double percentile = 0.99;
    bool resample = false, json = false, quiet = false;
};

// A verdict and the kind's report, filled by the compare* functions.
struct Outcome {
    ordered_json report;
    std::string summary, excess;
};

int notComparable(const Reporter& rep, const Options& o, const std::string& what) {
    return rep.error(kExitInput, o.b, "not comparable with " + o.a + ": " + what);
}

int compareSh(const Input& a, const Input& b, const DiffTolerances& tol, const Options& o, const Reporter& rep,
              Outcome& out) {
    Result<ShDiff> d = diffSh(a.sh, b.sh);
    if (!d) return rep.error(kExitInput, o.b, d.error().message);
    if (!d->mismatches.empty()) return notComparable(rep, o, "SH conventions differ: " + mismatchText(d->mismatches));
    out.report = shJson(*d);
    out.summary = shSummary(*d);
    out.excess = shExcess(*d, tol);
    return kExitOk;
}

// The EXR attributes that change what the pixels mean (docs/probediff.md#kinds).
std::vector<ConventionMismatch> attributeMismatches(const EnvImage& a, const EnvImage& b) {
    std::vector<ConventionMismatch> out;
    for (const char* key : {"irradianceNormalization", "probe:workingSpace"}) {
        auto ia = a.info.string_attributes.find(key), ib = b.info.string_attributes.find(key);
        const std::string va = ia == a.info.string_attributes.end() ? "(absent)" : ia->second;
        const std::string vb = ib == b.info.string_attributes.end() ? "(absent)" : ib->second;
        if (va != vb) out.push_back({key, va, vb});
    }
    return out;
}

std::string layoutText(const EnvLayout& l) {
    std::string s = std::string(layoutName(l.layout)) + " " + std::to_string(l.width) + "x" + std::to_string(l.height);
    if (l.layout == Layout::LatLong) s += " " + std::string(conventionName(l.convention));
    return s;
}

int compareEnv(const Input& a, const Input& b, const DiffTolerances& tol, const Options& o, const Reporter& rep,
               Outcome& out) {
    if (auto m = attributeMismatches(a.env, b.env); !m.empty()) return notComparable(rep, o, mismatchText(m));
    const EnvLayout& la = a.env.layout;
    const EnvLayout& lb = b.env.layout;
    const bool same = la.layout == lb.layout && la.width == lb.width && la.height == lb.height &&
                      (la.layout != Layout::LatLong || la.convention == lb.convention);
    std::vector<float> resampled;
    const float* pb = b.env.rgb.data();
    if (!same) {
        if (!o.resample)
            return notComparable(rep, o,
                                 "layouts differ: " + layoutText(la) + " (A) vs " + layoutText(lb) +
                                     " (B); --resample compares B resampled at A's texels");
        Result<std::vector<float>> r = resampleEnvironment(lb, b.env.rgb.data(), la);
        if (!r) return rep.error(kExitInput, o.b, r.error().message);
        resampled = std::move(*r);
        pb = resampled.data();
    }
    EnvDiffOptions eo;
    eo.percentile = o.percentile;
    Result<EnvDiff> d = diffEnvironment(la, a.env.rgb.data(), pb, eo);
    if (!d) return rep.error(kExitInput, o.b, d.error().message);
    out.report = envJson(*d, o.percentile);
    out.report["resampled"] = !same;
    out.summary = envSummary(*d, o.percentile) + (same ? "" : " (B resampled)");
    out.excess = envExcess(*d, tol);
    return kExitOk;
}

// The roughness of each level as the file states it (key probe:roughness, docs/specular.md#ktx2).
std::vector<CubeChainLevel> cubeChain(const KtxCube& c) {
    std::vector<double> roughness;
    for (const auto& [key, value] : c.key_values)
        if (key == "probe:roughness") {
            std::istringstream in(value);
            for (double r; in >> r;) roughness.push_back(r);
        }
    std::vector<CubeChainLevel> out;
    for (size_t k = 0; k < c.levels.size(); ++k) {
        CubeChainLevel l;
        l.size = c.levels[k].size;
        l.rgb = c.levels[k].rgb.data();
        if (roughness.size() == c.levels.size()) l.roughness = roughness[k];
        out.push_back(l);
    }
    return out;
}

int compareCube(const Input& a, const Input& b, const DiffTolerances& tol, const Options& o, const Reporter& rep,
                Outcome& out) {
    EnvDiffOptions eo;
    eo.percentile = o.percentile;
    Result<CubeDiff> d = diffCubeChains(cubeChain(a.cube), cubeChain(b.cube), eo);
    if (!d) return rep.error(kExitInput, o.b, d.error().message);
    if (!d->mismatches.empty()) return notComparable(rep, o, "cube chains differ: " + mismatchText(d->mismatches));
    out.report = cubeJson(*d, o.percentile);
    out.summary = cubeSummary(*d, o.percentile);
    out.excess = cubeExcess(*d, tol);
    return kExitOk;
}

int compareShadow(const Input& a, const Input& b, const DiffTolerances& tol, const Options& o, const Reporter& rep,
                  Outcome& out) {
    ShadowDiffOptions so;
    so.tol_depth = o.tol_depth;
    Result<ShadowDiff> d = diffShadows(a.shadow, b.shadow, so);
    if (!d) return rep.error(kExitInput, o.b, d.error().message);
    if (!d->mismatches.empty())
        return notComparable(rep, o, "shadow maps differ in kind: " + mismatchText(d->mismatches));
    out.report = shadowJson(*d);
    out.summary = shadowSummary(*d);
    out.excess = shadowExcess(*d, tol);
    return kExitOk;
}

int run(const Options& o, const Reporter& rep) {
    DiffTolerances tol;
    if (o.tol) tol.e = tol.matrix = *o.tol;
    if (o.tol_e) tol.e = *o.tol_e;
    tol.min_agree = o.min_agree;
    Result<Input> a = readInput(o.a);
    if (!a) return rep.error(a.error());
    Result<Input> b = readInput(o.b);
    if (!b) return rep.error(b.error());
    if (a->kind != b->kind)
        return notComparable(
            rep, o, std::string("different kinds: ") + kindName(a->kind) + " (A) vs " + kindName(b->kind) + " (B)");
    Outcome out;
    int code = kExitOk;
    switch (a->kind) {
        case Kind::Sh:
            code = compareSh(*a, *b, tol, o, rep, out);
            break;
        case Kind::Environment:
            code = compareEnv(*a, *b, tol, o, rep, out);
            break;
        case Kind::Shadow:
            code = compareShadow(*a, *b, tol, o, rep, out);
            break;
        case Kind::Cube:
            code = compareCube(*a, *b, tol, o, rep, out);
            break;
    }
    if (code != kExitOk) return code;
    const bool within = out.excess.empty();
    if (o.json) {
        ordered_json tj = {{"e", tol.e}, {"matrix", tol.matrix}, {"min_agree", tol.min_agree}};
        tj["depth"] = o.tol_depth ? ordered_json(*o.tol_depth) : ordered_json("bias.constant of each map of B");
        ordered_json doc = {{"generator", versionString("probediff")},
                            {"a", o.a},
                            {"b", o.b},
                            {"kind", kindName(a->kind)},
                            {"result", within ? "within tolerance" : "differs"},
                            {"reason", out.excess},
                            {"tolerances", tj},
                            {kindName(a->kind), out.report}};
        std::cout << prettyJson(doc) << std::flush;
    } else if (!o.quiet) {
        std::cout << out.summary << ": " << (within ? "within tolerance" : "DIFFERS: " + out.excess) << std::endl;
    }
    if (!std::cout) return rep.error(kExitOutput, "-", "cannot write to standard output");
    return within ? kExitOk : kExitDiffers;
}

}  // namespace

int main(int argc, char** argv) {
    initProcess();
    CLI::App app{
        "probediff: compare two outputs of probe's tools (SH JSON, environment/irradiance maps, specular KTX2 "
        "cubes, shadow-map sets) "
        "and exit 0 when they agree within the tolerances, 5 when they differ"};
    Options o;
    app.add_option("a", o.a,
                   "the file under test (shproject JSON, EXR/.hdr map or faces pattern with %s, specular KTX2, "
                   "shadowbake JSON)")
        ->required();
    app.add_option("b", o.b, "the reference, of the same kind")->required();
    app.add_option("--tol", o.tol,
                   "relative tolerance of every relative metric (default: --tol-e's, 1e-6 for matrices)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--tol-e", o.tol_e, "irradiance/radiance: max relative difference (default 1e-3)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--tol-depth", o.tol_depth,
                   "shadow maps: depth tolerance in world units (default: each map's bias.constant)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--min-agree", o.min_agree, "shadow maps: least share of texels that agree (default 0.999)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_option("--percentile", o.percentile, "maps: the reported percentile of the relative error (default 0.99)")
        ->check(CLI::Range(0.0, 1.0));
    app.add_flag("--resample", o.resample, "maps of different layouts or sizes: compare B resampled at A's texels");
    app.add_flag("--json", o.json, "the whole report as one JSON document on stdout");
    addCommonFlags(app, o.quiet);
    Reporter rep("probediff");
    int code = 0;
    if (!parse(app, argc, argv, rep, code)) return code;
    rep.setQuiet(o.quiet);
    return run(o, rep);
}
