// SPDX-License-Identifier: Apache-2.0
// probe_make_samples: writes the deterministic sample inputs of data_samples/ (analytic
// environments as texel area averages, and small glTF scenes), or with --bench the large
// environment maps the benchmarks read. See data_samples/README.md.
#include <filesystem>
#include <string>
#include <vector>

#include <cli_common.h>

#include "env_samples.h"
#include "gltf_samples.h"

namespace {

using namespace probe;
using namespace probe::samples;

struct Options {
    std::string out_dir;
    std::string bench_dir;
    int threads = 0;
    bool quiet = false;
};

struct EnvJob {
    std::string file;
    Environment (*env)();
    EnvLayout layout;
    bool hdr = false;  // also write the same pixels as a Radiance .hdr
};

EnvLayout latlong(int w) { return {Layout::LatLong, LatLongConvention::Gltf, w, w / 2}; }
EnvLayout hcross(int face) { return {Layout::HCross, LatLongConvention::Gltf, 4 * face, 3 * face}; }
EnvLayout vcross(int face) { return {Layout::VCross, LatLongConvention::Gltf, 3 * face, 4 * face}; }
EnvLayout angular(int size) { return {Layout::Angular, LatLongConvention::Gltf, size, size}; }

int writeEnv(const cli::Reporter& rep, const std::string& dir, const EnvJob& job, const Sampling& sampling,
             const ExecOptions& exec) {
    const std::string path = dir + "/" + job.file;
    auto rgb = rasterise(job.env(), job.layout, sampling, exec);
    if (!rgb) return rep.error(rgb.error());
    if (Status s = writeEnvExr(path + ".exr", job.layout, *rgb); !s) return rep.error(s.error());
    rep.note(path + ".exr", "written");
    if (job.hdr) {
        if (Status s = writeEnvHdr(path + ".hdr", job.layout.width, job.layout.height, *rgb); !s) {
            return rep.error(s.error());
        }
        rep.note(path + ".hdr", "written");
    }
    return cli::kExitOk;
}

int writeSamples(const cli::Reporter& rep, const std::string& dir, const ExecOptions& exec) {
    // Committed files: 8x8 sub-cells per texel, split 9 times (to 1/4096 of a texel) near edges.
    const Sampling sampling{8, 9};
    const std::vector<EnvJob> jobs = {
        {"sky_sun_latlong", skySun, latlong(256), true},  {"sky_sun_hcross", skySun, hcross(64), false},
        {"studio_latlong", studio, latlong(256), false},  {"studio_vcross", studio, vcross(64), false},
        {"furnace_latlong", furnace, latlong(64), false}, {"furnace_hcross", furnace, hcross(16), false},
        {"sky_sun_angular", skySun, angular(256), true},
    };
    for (const EnvJob& job : jobs) {
        if (int rc = writeEnv(rep, dir, job, sampling, exec); rc != cli::kExitOk) return rc;
    }
    struct SceneJob {
        const char* name;
        SceneLight light;
        bool external_bin;
    };
    for (const SceneJob& s :
         {SceneJob{"ground_box_sun", SceneLight::Directional, true},
          SceneJob{"ground_box_spot", SceneLight::Spot, true}, SceneJob{"ground_box_point", SceneLight::Point, false},
          SceneJob{"no_lights", SceneLight::None, false}}) {
        if (Status st = writeGroundBoxScene(dir, s.name, s.light, s.external_bin); !st) return rep.error(st.error());
        rep.note(dir + "/" + s.name + ".gltf", "written");
    }
    return cli::kExitOk;
}

int writeBench(const cli::Reporter& rep, const std::string& dir, const ExecOptions& exec) {
    // Large inputs: coarser supersampling (texels are 4-32x smaller than the committed ones) and
    // +-5% per-texel noise so the codecs see photo-like entropy, not constant rows.
    const Sampling sampling{2, 4, 0.05};
    for (int w : {1024, 2048, 4096, 8192}) {
        const std::string name = "bench_sky_sun_" + std::to_string(w) + "x" + std::to_string(w / 2);
        if (int rc = writeEnv(rep, dir, {name, skySun, latlong(w), true}, sampling, exec); rc != cli::kExitOk) {
            return rc;
        }
    }
    return cli::kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
    cli::initProcess();
    CLI::App app{"probe_make_samples: write the deterministic sample inputs of data_samples/"};
    Options opt;
    app.add_option("out_dir", opt.out_dir, "directory for the sample files (e.g. data_samples)");
    app.add_option(
        "--bench", opt.bench_dir,
        "write 1024x512, 2048x1024, 4096x2048 and 8192x4096 lat-long EXR and .hdr benchmark inputs into DIR");
    app.add_option("--threads", opt.threads, "worker threads (0 = all)")->check(CLI::NonNegativeNumber);
    cli::addCommonFlags(app, opt.quiet);
    cli::Reporter rep("probe_make_samples");
    int rc = 0;
    if (!cli::parse(app, argc, argv, rep, rc)) return rc;
    rep.setQuiet(opt.quiet);
    if (opt.out_dir.empty() == opt.bench_dir.empty()) {
        return rep.error(cli::kExitUsage, "", "give exactly one of OUT_DIR or --bench DIR");
    }
    const std::string dir = opt.out_dir.empty() ? opt.bench_dir : opt.out_dir;
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec || !std::filesystem::is_directory(dir)) {
        return rep.error(cli::kExitOutput, dir, "cannot create the output directory (" + ec.message() + ")");
    }
    ExecOptions exec;
    exec.threads = opt.threads;
    return opt.out_dir.empty() ? writeBench(rep, dir, exec) : writeSamples(rep, dir, exec);
}
