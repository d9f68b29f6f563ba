// SPDX-License-Identifier: Apache-2.0
// Irradiance maps: SH evaluation (Ramamoorthi & Hanrahan 2001, "An Efficient Representation for
// Irradiance Environment Maps") and the exact cosine convolution used as ground truth.
//
// The exact method is a dense sum over (output normal, input texel) pairs: 8192 normals x 524288
// texels for the 128x64-from-1024x512 target, 4.3e9 pairs. It is written so that the compiler
// vectorises across 16 normals (no reassociation needed, so no -ffast-math): each input sample is
// broadcast and 16 independent accumulators advance together. Partial sums run in float over
// chunks of kChunk samples and are added to double accumulators in sample order, which keeps the
// float rounding at ~1e-7 relative and the result independent of the thread count (each normal is
// reduced by exactly one thread, always in the same order).
#include <probe/irradiance.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace probe {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kLanes = 16;   // normals per kernel block (two AVX registers of float)
constexpr int kChunk = 128;  // samples per float partial sum
constexpr int kBlocksPerProgressStep = 32;

double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

bool finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// x - sin(x) without cancellation for small x (series to x^11).
double xMinusSin(double x) {
    if (std::abs(x) > 0.1) return x - std::sin(x);
    double x2 = x * x;
    return x * x2 * (1.0 / 6 - x2 * (1.0 / 120 - x2 * (1.0 / 5040 - x2 * (1.0 / 362880 - x2 / 39916800.0))));
}

// Closed-form texel moments of the gltf lat-long layout: for the cell theta in [t0, t1] (from +Y),
// phi in [p0, p1], with d = (sin t cos p, cos t, sin t sin p) and dOmega = sin t dt dp:
//   int x = S2 (sin p1 - sin p0),  int y = (sin^2 t1 - sin^2 t0)/2 dphi,  int z = S2 (cos p0 - cos p1),
//   Omega = (cos t0 - cos t1) dphi, where S2 = int sin^2 t dt. Differences are written as products
// (sin a - sin b = 2 cos((a+b)/2) sin((a-b)/2), ...) to avoid cancellation.
struct LatLongMoments {
    std::vector<double> row_s2, row_y, row_omega;  // per row: S2, (sin^2 t1 - sin^2 t0)/2, cos t0 - cos t1
    std::vector<double> col_x, col_z;              // per column: sin p1 - sin p0, cos p0 - cos p1
    double dphi = 0.0;
};

LatLongMoments latLongMoments(int w, int h) {
    LatLongMoments m;
    m.dphi = 2.0 * kPi / w;
    m.row_s2.resize(h);
    m.row_y.resize(h);
    m.row_omega.resize(h);
    for (int j = 0; j < h; ++j) {
        double t0 = kPi * j / h, t1 = kPi * (j + 1) / h, tc = 0.5 * (t0 + t1);
        double st = std::sin(tc);
        // S2 = dt/2 - cos(t0+t1) sin(dt)/2 = (dt - sin dt)/2 + sin(dt) sin^2(tc)
        m.row_s2[j] = 0.5 * xMinusSin(t1 - t0) + std::sin(t1 - t0) * st * st;
        m.row_y[j] = 0.5 * std::sin(t0 + t1) * std::sin(t1 - t0);
        m.row_omega[j] = 2.0 * st * std::sin(0.5 * (t1 - t0));
    }
    m.col_x.resize(w);
    m.col_z.resize(w);
    const double half = std::sin(0.5 * m.dphi);
    for (int i = 0; i < w; ++i) {
        double pc = 2.0 * kPi * ((i + 0.5) / w - 0.5);
        m.col_x[i] = 2.0 * std::cos(pc) * half;
        m.col_z[i] = 2.0 * std::sin(pc) * half;
    }
    return m;
}

// Geometry of every texel of a layout: the mean direction (unnormalised moment / Omega) for gltf
// lat-long, else the centre direction, and the solid angle.
struct TexelSet {
    std::vector<glm::dvec3> dir;
    std::vector<double> omega;
};

TexelSet inputTexels(const EnvLayout& env, const glm::dmat3& transform) {
    TexelSet t;
    const int images = imageCount(env);
    const size_t per = size_t(env.width) * size_t(env.height);
    t.dir.resize(per * images);
    t.omega.resize(per * images);
    if (env.layout == Layout::LatLong && env.convention == LatLongConvention::Gltf) {
        LatLongMoments m = latLongMoments(env.width, env.height);
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i) {
                size_t k = size_t(j) * env.width + i;
                double omega = m.row_omega[j] * m.dphi;
                glm::dvec3 c(m.row_s2[j] * m.col_x[i], m.row_y[j] * m.dphi, m.row_s2[j] * m.col_z[i]);
                t.omega[k] = omega;
                t.dir[k] = transform * (c / omega);
            }
        return t;
    }
    for (int im = 0; im < images; ++im)
        for (int j = 0; j < env.height; ++j)
            for (int i = 0; i < env.width; ++i) {
                size_t k = im * per + size_t(j) * env.width + i;
                TexelGeometry g = texelGeometry(env, im, i, j);
                t.omega[k] = g.solid_angle;
                t.dir[k] = transform * g.dir;
            }
    return t;
}

void pushSample(CosineSamples& s, const glm::dvec3& a, const glm::dvec3& w) {
    s.ax.push_back(float(a.x));
    s.ay.push_back(float(a.y));
    s.az.push_back(float(a.z));
    s.wr.push_back(float(w.x));
    s.wg.push_back(float(w.y));
    s.wb.push_back(float(w.z));
}

// The kernel: 16 normals against every sample. Compiled twice on x86-64 (AVX2 and baseline SSE2)
// and chosen at load time; both clones do the same IEEE operations per lane (no FMA: AVX2 alone
// does not enable it, and ISO C++ mode keeps -ffp-contract=off), so results are identical.
#if defined(__x86_64__) && defined(__GNUC__) && defined(__linux__) && !defined(PROBE_NO_TARGET_CLONES)
__attribute__((target_clones("avx2", "default")))
#endif
void kernelBlock(const float* __restrict nx, const float* __restrict ny, const float* __restrict nz,
                 const float* __restrict ax, const float* __restrict ay, const float* __restrict az,
                 const float* __restrict wr, const float* __restrict wg, const float* __restrict wb,
                 size_t count, double* __restrict out /* 3 * kLanes */) {
    double sum_r[kLanes] = {}, sum_g[kLanes] = {}, sum_b[kLanes] = {};
    float lx[kLanes], ly[kLanes], lz[kLanes];
    for (int k = 0; k < kLanes; ++k) {
        lx[k] = nx[k];
        ly[k] = ny[k];
        lz[k] = nz[k];
    }
    for (size_t c0 = 0; c0 < count; c0 += kChunk) {
        const size_t c1 = std::min(count, c0 + size_t(kChunk));
        float acc_r[kLanes] = {}, acc_g[kLanes] = {}, acc_b[kLanes] = {};
        for (size_t i = c0; i < c1; ++i) {
            const float x = ax[i], y = ay[i], z = az[i], r = wr[i], g = wg[i], b = wb[i];
            for (int k = 0; k < kLanes; ++k) {
                float d = lx[k] * x + ly[k] * y + lz[k] * z;
                d = d > 0.0f ? d : 0.0f;
                acc_r[k] += d * r;
                acc_g[k] += d * g;
                acc_b[k] += d * b;
            }
        }
        for (int k = 0; k < kLanes; ++k) {
            sum_r[k] += acc_r[k];
            sum_g[k] += acc_g[k];
            sum_b[k] += acc_b[k];
        }
    }
    for (int k = 0; k < kLanes; ++k) {
        out[k] = sum_r[k];
        out[kLanes + k] = sum_g[k];
        out[2 * kLanes + k] = sum_b[k];
    }
}

Status checkCoeffs(const ShCoeffs& c) {
    if (c.order < 0 || c.order > kMaxShOrder)
        return makeError(ErrorCode::InvalidArgument,
                         "SH order " + std::to_string(c.order) + " outside 0.." + std::to_string(kMaxShOrder));
    if (c.rgb.size() != size_t(shCoeffCount(c.order)))
        return makeError(ErrorCode::InvalidArgument, "expected " + std::to_string(shCoeffCount(c.order)) +
                                                         " SH coefficients for order " + std::to_string(c.order) +
                                                         ", got " + std::to_string(c.rgb.size()));
    for (size_t i = 0; i < c.rgb.size(); ++i)
        for (int ch = 0; ch < 3; ++ch)
            if (!std::isfinite(c.rgb[i][ch]))
                return makeError(ErrorCode::NonFinite,
                                 "SH coefficient " + std::to_string(i) + " is not finite (NaN or Inf)");
    return {};
}

}  // namespace

std::string_view normalizationName(IrradianceNormalization n) { return n == IrradianceNormalization::E ? "E" : "E/pi"; }

std::optional<IrradianceNormalization> parseNormalization(std::string_view name) {
    if (name == "E") return IrradianceNormalization::E;
    if (name == "E/pi") return IrradianceNormalization::EOverPi;
    return std::nullopt;
}

void layoutDirections(const EnvLayout& layout, std::vector<glm::dvec3>& dirs, std::vector<double>& solid_angles) {
    const int images = imageCount(layout);
    const size_t per = size_t(layout.width) * size_t(layout.height);
    dirs.resize(per * images);
    solid_angles.resize(per * images);
    for (int im = 0; im < images; ++im)
        for (int j = 0; j < layout.height; ++j)
            for (int i = 0; i < layout.width; ++i) {
                size_t k = im * per + size_t(j) * layout.width + i;
                TexelGeometry g = texelGeometry(layout, im, i, j);
                dirs[k] = g.dir;
                solid_angles[k] = g.solid_angle;
            }
}

// ---------------------------------------------------------------------------------------------
// SH method

glm::dvec3 shIrradiance(const ShCoeffs& radiance, const glm::dvec3& n) {
    return evalSh(irradianceFromRadiance(radiance), n);
}

Result<IrradianceMap> shIrradianceMap(const ShCoeffs& radiance, const EnvLayout& out, IrradianceNormalization norm,
                                      const ExecOptions& exec) {
    if (Status st = validateLayout(out); !st)
        return makeError(ErrorCode::InvalidArgument, "output layout: " + st.error().message);
    if (Status st = checkCoeffs(radiance); !st) return st.error();
    const ShCoeffs e = irradianceFromRadiance(radiance);
    const double scale = norm == IrradianceNormalization::EOverPi ? 1.0 / kPi : 1.0;
    IrradianceMap map;
    map.layout = out;
    const int images = imageCount(out);
    const size_t per = size_t(out.width) * size_t(out.height);
    map.rgb.assign(per * images * 3, 0.0f);
    parallelFor(exec, (long long)images * out.height, [&](long long row) {
        const int im = int(row / out.height), j = int(row % out.height);
        for (int i = 0; i < out.width; ++i) {
            TexelGeometry g = texelGeometry(out, im, i, j);
            if (!(g.solid_angle > 0.0)) continue;
            glm::dvec3 v = evalSh(e, g.dir) * scale;
            float* p = &map.rgb[(im * per + size_t(j) * out.width + i) * 3];
            p[0] = float(v.x);
            p[1] = float(v.y);
            p[2] = float(v.z);
        }
    });
    return map;
}

// ---------------------------------------------------------------------------------------------
// Exact method

Result<CosineSamples> cosineSamples(const EnvLayout& in, const float* rgb, const ExactOptions& opt) {
    if (Status st = validateLayout(in); !st)
        return makeError(ErrorCode::InvalidArgument, "input layout: " + st.error().message);
    if (opt.prefilter < 1)
        return makeError(ErrorCode::InvalidArgument, "prefilter factor must be >= 1 (1 = full resolution)");
    const int images = imageCount(in);
    const size_t per = size_t(in.width) * size_t(in.height);
    const size_t total = per * images;

    // non-finite texels: counted, first position reported (docs/conventions.md#input-errors-exit-codes-and-limits)
    long long nonfinite = 0;
    size_t first_bad = 0;
    for (size_t k = 0; k < total; ++k)
        if (!finite3(rgb + 3 * k)) {
            if (nonfinite++ == 0) first_bad = k;
        }
    if (nonfinite > 0 && opt.nonfinite == NonfinitePolicy::Error) {
        const size_t im = first_bad / per, rem = first_bad % per;
        std::string where = "(";  // built step by step: GCC 12 -Wrestrict false positive on "(" + string
        where += std::to_string(rem % in.width);
        where += ", ";
        where += std::to_string(rem / in.width);
        where += ")";
        if (images > 1) where += " of face " + std::to_string(im);
        return makeError(ErrorCode::NonFinite,
                         std::to_string(nonfinite) + " non-finite (NaN/Inf) pixels, first at " + where, {},
                         ErrorHint::NonfiniteZero);
    }
    auto texel = [&](size_t k) -> glm::dvec3 {
        const float* p = rgb + 3 * k;
        if (!finite3(p)) return glm::dvec3(0.0);
        return glm::dvec3(p[0], p[1], p[2]);
    };

    const TexelSet geo = inputTexels(in, opt.transform);
    CosineSamples s;
    // energy with Neumaier-compensated summation (millions of terms; a plain double sum drifts ~1e-11)
    glm::dvec3 comp(0.0);
    for (size_t k = 0; k < total; ++k) {
        if (!(geo.omega[k] > 0.0)) continue;
        ++s.input_texels;
        const glm::dvec3 v = texel(k) * geo.omega[k];
        for (int c = 0; c < 3; ++c) {
            const double t = s.energy[c] + v[c];
            comp[c] += std::abs(s.energy[c]) >= std::abs(v[c]) ? (s.energy[c] - t) + v[c] : (v[c] - t) + s.energy[c];
            s.energy[c] = t;
        }
    }
    s.energy += comp;

    if (opt.prefilter == 1) {
        s.ax.reserve(s.input_texels);
        s.ay.reserve(s.input_texels);
        s.az.reserve(s.input_texels);
        s.wr.reserve(s.input_texels);
        s.wg.reserve(s.input_texels);
        s.wb.reserve(s.input_texels);
        for (size_t k = 0; k < total; ++k)
            if (geo.omega[k] > 0.0) pushSample(s, geo.dir[k], texel(k) * geo.omega[k]);
        return s;
    }

    // prefilter: mean luminance (solid-angle weighted) sets the "bright" threshold
    double sum_y = 0.0, sum_omega = 0.0;
    for (size_t k = 0; k < total; ++k)
        if (geo.omega[k] > 0.0) {
            glm::dvec3 l = texel(k);
            sum_y += luminance(l.x, l.y, l.z) * geo.omega[k];
            sum_omega += geo.omega[k];
        }
    const double mean_y = sum_omega > 0.0 ? sum_y / sum_omega : 0.0;
    const double threshold = mean_y > 0.0 ? opt.bright_factor * mean_y : INFINITY;
    const int n = opt.prefilter;
    for (int im = 0; im < images; ++im)
        for (int bj = 0; bj < in.height; bj += n)
            for (int bi = 0; bi < in.width; bi += n) {
                glm::dvec3 w(0.0), v(0.0), g(0.0);
                double sy = 0.0, so = 0.0;
                bool negative = false;
                for (int j = bj; j < std::min(in.height, bj + n); ++j)
                    for (int i = bi; i < std::min(in.width, bi + n); ++i) {
                        const size_t k = im * per + size_t(j) * in.width + i;
                        const double om = geo.omega[k];
                        if (!(om > 0.0)) continue;
                        const glm::dvec3 l = texel(k);
                        const double y = luminance(l.x, l.y, l.z);
                        if (y > threshold) {  // keep bright texels (the sun) at full resolution
                            pushSample(s, geo.dir[k], l * om);
                            ++s.bright_texels;
                            continue;
                        }
                        w += l * om;
                        v += (y * om) * geo.dir[k];
                        g += om * geo.dir[k];
                        sy += y * om;
                        so += om;
                        negative = negative || y < 0.0;
                    }
                if (!(so > 0.0)) continue;
                // luminance-weighted mean direction: exact for the block's luminance wherever the
                // whole block is above the horizon; the geometric mean when luminance is not positive
                const glm::dvec3 a = (sy > 0.0 && !negative) ? v / sy : g / so;
                pushSample(s, a, w);
            }
    return s;
}

std::vector<glm::dvec3> exactIrradiance(const CosineSamples& samples, const std::vector<glm::dvec3>& normals,
                                        const ExecOptions& exec) {
    const size_t count = normals.size();
    std::vector<glm::dvec3> result(count, glm::dvec3(0.0));
    const long long blocks = (long long)((count + kLanes - 1) / kLanes);
    auto run_block = [&](long long b) {
        float nx[kLanes] = {}, ny[kLanes] = {}, nz[kLanes] = {};
        const size_t base = size_t(b) * kLanes;
        const int lanes = int(std::min<size_t>(kLanes, count - base));
        for (int k = 0; k < lanes; ++k) {
            nx[k] = float(normals[base + k].x);
            ny[k] = float(normals[base + k].y);
            nz[k] = float(normals[base + k].z);
        }
        double out[3 * kLanes];
        kernelBlock(nx, ny, nz, samples.ax.data(), samples.ay.data(), samples.az.data(), samples.wr.data(),
                    samples.wg.data(), samples.wb.data(), samples.size(), out);
        for (int k = 0; k < lanes; ++k) result[base + k] = glm::dvec3(out[k], out[kLanes + k], out[2 * kLanes + k]);
    };
    // batches so that progress is reported from the calling thread between them
    const long long batch = std::max<long long>(1, (long long)resolvedThreads(exec) * kBlocksPerProgressStep);
    for (long long b0 = 0; b0 < blocks; b0 += batch) {
        const long long nb = std::min(batch, blocks - b0);
        parallelFor(exec, nb, [&](long long b) { run_block(b0 + b); });
        if (exec.progress) exec.progress(std::min<long long>((long long)count, (b0 + nb) * kLanes), (long long)count);
    }
    return result;
}

Result<IrradianceMap> exactIrradianceMap(const EnvLayout& in, const float* rgb, const EnvLayout& out,
                                         IrradianceNormalization norm, const ExactOptions& opt,
                                         const ExecOptions& exec) {
    if (Status st = validateLayout(out); !st)
        return makeError(ErrorCode::InvalidArgument, "output layout: " + st.error().message);
    Result<CosineSamples> samples = cosineSamples(in, rgb, opt);
    if (!samples) return samples.error();
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(out, dirs, omega);
    std::vector<glm::dvec3> normals;
    std::vector<size_t> where;
    normals.reserve(dirs.size());
    where.reserve(dirs.size());
    for (size_t k = 0; k < dirs.size(); ++k)
        if (omega[k] > 0.0) {
            normals.push_back(dirs[k]);
            where.push_back(k);
        }
    std::vector<glm::dvec3> e = exactIrradiance(*samples, normals, exec);
    const double scale = norm == IrradianceNormalization::EOverPi ? 1.0 / kPi : 1.0;
    IrradianceMap map;
    map.layout = out;
    map.rgb.assign(dirs.size() * 3, 0.0f);
    for (size_t q = 0; q < where.size(); ++q)
        for (int c = 0; c < 3; ++c) map.rgb[where[q] * 3 + c] = float(e[q][c] * scale);
    return map;
}

long long exactIrradianceBytes(const EnvLayout& in, const EnvLayout& out, int prefilter) {
    const double texels = double(in.width) * in.height * imageCount(in);
    const double normals = double(out.width) * out.height * imageCount(out);
    const double p = std::max(1, prefilter);
    const double bytes = texels * (12.0 + 32.0 + 24.0 / (p * p)) + normals * 100.0;
    return bytes >= 9.0e18 ? (long long)9.0e18 : (long long)bytes;
}

// ---------------------------------------------------------------------------------------------
// Comparison

Result<IrradianceComparison> compareIrradiance(const IrradianceMap& a, const IrradianceMap& reference) {
    const EnvLayout& la = a.layout;
    const EnvLayout& lb = reference.layout;
    if (Status st = validateLayout(lb); !st) return makeError(ErrorCode::InvalidArgument, st.error().message);
    if (la.layout != lb.layout || la.width != lb.width || la.height != lb.height ||
        (la.layout == Layout::LatLong && la.convention != lb.convention))
        return makeError(ErrorCode::InvalidArgument,
                         "the two maps differ in layout or size (" + std::string(layoutName(la.layout)) + " " +
                             std::to_string(la.width) + "x" + std::to_string(la.height) + " vs " +
                             std::string(layoutName(lb.layout)) + " " + std::to_string(lb.width) + "x" +
                             std::to_string(lb.height) + ")");
    if (a.rgb.size() != reference.rgb.size())
        return makeError(ErrorCode::InvalidArgument, "the two maps hold different numbers of pixels");
    std::vector<glm::dvec3> dirs;
    std::vector<double> omega;
    layoutDirections(lb, dirs, omega);
    if (a.rgb.size() != omega.size() * 3)
        return makeError(ErrorCode::InvalidArgument, "pixel count does not match the layout");

    auto value = [](const IrradianceMap& m, size_t k, int c) -> double {
        const float* p = &m.rgb[k * 3];
        return c < 3 ? double(p[c]) : luminance(p[0], p[1], p[2]);
    };
    ErrorStats st[4];
    for (int c = 0; c < 4; ++c) {
        double sum_omega = 0.0, sum_abs = 0.0, max_abs_b = 0.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            if (!(omega[k] > 0.0)) continue;
            const double b = value(reference, k, c);
            sum_omega += omega[k];
            sum_abs += omega[k] * std::abs(b);
            max_abs_b = std::max(max_abs_b, std::abs(b));
        }
        const double eps = sum_omega > 0.0 ? 1e-3 * sum_abs / sum_omega : 0.0;
        double sum_rel = 0.0, max_rel = 0.0, sum_d2 = 0.0, sum_b2 = 0.0, max_d = 0.0;
        for (size_t k = 0; k < omega.size(); ++k) {
            if (!(omega[k] > 0.0)) continue;
            const double av = value(a, k, c), b = value(reference, k, c);
            const double d = std::abs(av - b);
            const double den = std::max(std::abs(b), eps);
            const double rel = den > 0.0 ? d / den : (d > 0.0 ? INFINITY : 0.0);
            sum_rel += omega[k] * rel;
            max_rel = std::max(max_rel, rel);
            sum_d2 += omega[k] * d * d;
            sum_b2 += omega[k] * b * b;
            max_d = std::max(max_d, d);
        }
        st[c].mean_rel = sum_omega > 0.0 ? sum_rel / sum_omega : 0.0;
        st[c].max_rel = max_rel;
        st[c].rel_l2 = sum_b2 > 0.0 ? std::sqrt(sum_d2 / sum_b2) : (sum_d2 > 0.0 ? INFINITY : 0.0);
        st[c].max_rel_to_max = max_abs_b > 0.0 ? max_d / max_abs_b : (max_d > 0.0 ? INFINITY : 0.0);
    }
    return IrradianceComparison{st[0], st[1], st[2], st[3]};
}

}  // namespace probe
