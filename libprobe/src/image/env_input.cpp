// SPDX-License-Identifier: Apache-2.0
#include <probe/env_input.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>
#include <memory>

#include <probe/color.h>

namespace probe {

namespace {

struct OpenedEnv {
    std::vector<std::unique_ptr<ImageReader>> readers;
    EnvLayout layout;
    LatLongSource latlong_source = LatLongSource::Default;
    glm::dmat3 transform{1.0};
    std::unique_ptr<ColorConverter> converter;
    std::string colorspace;
    std::vector<std::string> warnings;
};

// The rows of all images, numbered r = image * height + y, flow in order from a decoder to the
// projecting thread (the consumer) through a ring of `cap` rows. The decoder reads up to `step`
// rows at a time and publishes each read at once; the consumer takes the rows decoded so far
// (up to cap - step of them, as far as the ring's end or the image's end) in one batch and hands
// them back when it is done with them. So the two threads overlap with as little memory in flight as one chunk of
// the decode floor, and whichever is slower sets the pace without a per-chunk hand-over.
// The consumer polls for up to kSpin before it sleeps on rows (waking a sleeping thread costs
// both sides a system call, and an idle vCPU can take longer to run again than a read takes),
// yielding its CPU between polls: when another thread or process needs that CPU (the decoder on
// a machine whose other core is busy) it runs at once instead of after the spin
// (docs/performance.md#threads-under-load).
// The decoder sleeps at once when the ring is full: the consumer is then the slower stage, may
// be using every core for a big batch, and a spinning decoder would take one from it.
// Inline mode (one thread): next() decodes the next `step` rows itself.
class RowPipe {
public:
    using ReadFn = std::function<Status(size_t r, size_t n, float* out)>;  // rows [r, r + n), one image

    RowPipe(size_t rows, size_t image_rows, size_t row_floats, size_t step, size_t cap, ReadFn read, bool inline_mode)
        : m_rows(rows),
          m_image_rows(image_rows),
          m_row_floats(row_floats),
          m_step(step),
          m_cap(inline_mode ? step : cap),
          m_read(std::move(read)),
          m_inline(inline_mode) {
        m_ring.resize(m_cap * m_row_floats);
        if (!m_inline) m_thread = std::thread([this] { run(); });
    }
    ~RowPipe() {
        if (m_inline) return;
        m_stop.store(true);
        wake(m_producer_sleeps, true);
        m_thread.join();
    }
    RowPipe(const RowPipe&) = delete;
    RowPipe& operator=(const RowPipe&) = delete;

    /// The rows from r on that are decoded: [r, r + n) at data (1 <= n <= cap - step, one image). `waited`
    /// tells whether none was decoded yet when asked. Rows are taken in order, each once.
    Status next(size_t r, float*& data, size_t& n, bool& waited) {
        if (m_inline) {
            n = std::min({m_step, m_image_rows - r % m_image_rows, m_rows - r});
            waited = true;
            data = m_ring.data();
            return m_read(r, n, m_ring.data());
        }
        waited = m_decoded.load() <= r;
        if (waited) await(m_consumer_sleeps, kSpin, [&] { return m_decoded.load() > r || m_failed.load(); });
        const size_t d = m_decoded.load();
        if (d <= r) return m_error;  // m_failed: m_error was written before it
        // At most cap - step rows: the decoder always has room for its next read meanwhile.
        n = std::min({d - r, m_cap - m_step, m_cap - r % m_cap, m_image_rows - r % m_image_rows});
        data = slot(r);
        return Status();
    }
    /// The consumer is done with the rows before r_end.
    void consumed(size_t r_end) {
        if (m_inline) return;
        m_consumed.store(r_end);
        wake(m_producer_sleeps);
    }

private:
    static constexpr std::chrono::microseconds kSpin{200};

    float* slot(size_t r) { return m_ring.data() + (r % m_cap) * m_row_floats; }

    // Polls (yielding) until ready() or for `spin`, then sleeps until ready(). The flag and the atomics are
    // sequentially consistent, so either the waker sees the flag or the waiter sees the change.
    template <class Ready>
    void await(std::atomic<bool>& sleeps, std::chrono::microseconds spin, Ready ready) {
        const auto deadline = std::chrono::steady_clock::now() + spin;
        while (!ready() && std::chrono::steady_clock::now() < deadline) std::this_thread::yield();
        if (ready()) return;
        std::unique_lock<std::mutex> lock(m_mutex);
        sleeps.store(true);
        m_cv.wait(lock, ready);
        sleeps.store(false);
    }
    void wake(std::atomic<bool>& sleeps, bool always = false) {
        if (!always && !sleeps.load()) return;
        { std::lock_guard<std::mutex> lock(m_mutex); }
        m_cv.notify_all();
    }

    void run() {
        for (size_t r = 0; r < m_rows;) {
            const size_t n = std::min({m_step, m_image_rows - r % m_image_rows, m_cap - r % m_cap, m_rows - r});
            // Room for rows [r, r + n): the consumer is done with the rows that used those slots.
            auto room = [&] { return m_stop.load() || m_consumed.load() + m_cap >= r + n; };
            if (!room()) await(m_producer_sleeps, std::chrono::microseconds(0), room);
            if (m_stop.load()) return;
            Status st = m_read(r, n, slot(r));
            if (!st) {
                m_error = st;
                m_failed.store(true);
                wake(m_consumer_sleeps);
                return;
            }
            r += n;
            m_decoded.store(r);
            wake(m_consumer_sleeps);
        }
    }

    size_t m_rows, m_image_rows, m_row_floats, m_step, m_cap;
    ReadFn m_read;
    bool m_inline;
    std::vector<float> m_ring;
    Status m_error;                                   // written by the decoder before m_failed
    std::atomic<size_t> m_decoded{0}, m_consumed{0};  // rows [0, m_decoded) are decoded
    std::atomic<bool> m_failed{false}, m_stop{false};
    std::atomic<bool> m_producer_sleeps{false}, m_consumer_sleeps{false};
    std::mutex m_mutex;
    std::condition_variable m_cv;
    std::thread m_thread;  // last: started once everything above exists
};

// NegativePolicy applied to rows as they are read, in row order, counting the pixels with a
// negative finite channel and remembering the first (docs/cli.md#negative-pixels).
class NegativeFilter {
public:
    NegativeFilter(NegativePolicy p, const EnvLayout& layout) : m_policy(p), m_faces(layout.layout == Layout::Faces) {}
    /// Rows [y0, y0 + rows) of image `image`, `w` RGB pixels each, in place.
    Status apply(int image, int y0, int rows, int w, float* rgb, const std::string& path) {
        const size_t n = size_t(w) * size_t(rows);
        // The common case first, in one branch-free (vectorisable) pass: no negative finite value.
        bool any = false;
        for (size_t k = 0; k < 3 * n; ++k) any |= (rgb[k] < 0.0f) & (rgb[k] > -kInf);
        if (!any) return {};
        for (size_t k = 0; k < n; ++k) {
            float* p = rgb + 3 * k;
            // -Inf is not finite: the non-finite policy handles it (and NaN fails every comparison).
            const bool neg = (p[0] < 0.0f && std::isfinite(p[0])) || (p[1] < 0.0f && std::isfinite(p[1])) ||
                             (p[2] < 0.0f && std::isfinite(p[2]));
            if (!neg) continue;
            if (m_seen.count++ == 0) {
                m_seen.first_image = image;
                m_seen.first_x = int(k % size_t(w));
                m_seen.first_y = y0 + int(k / size_t(w));
            }
            if (m_policy == NegativePolicy::Error)
                return makeError(ErrorCode::InputInvalid,
                                 "a pixel has a negative value, the first at " + position(m_seen, m_faces), path,
                                 ErrorHint::Negative);
            if (m_policy == NegativePolicy::Zero)
                for (int c = 0; c < 3; ++c)
                    if (p[c] < 0.0f && std::isfinite(p[c])) p[c] = 0.0f;
        }
        return {};
    }
    const NegativePixels& seen() const { return m_seen; }
    /// The warning for the pixels seen, under NegativePolicy::Keep ("" otherwise or when none).
    std::string warning(const EnvLayout& layout) const {
        return m_policy == NegativePolicy::Keep ? negativeWarning(m_seen, layout) : std::string();
    }
    /// "(x, y)", and " of face N" for six files: as the non-finite pixels are reported.
    static std::string position(const NegativePixels& n, bool faces) {
        std::string where = "(";  // step by step: GCC 12 -Wrestrict false positive on "(" + string
        where += std::to_string(n.first_x);
        where += ", ";
        where += std::to_string(n.first_y);
        where += ")";
        if (faces) where += " of face " + std::to_string(n.first_image);
        return where;
    }

private:
    static constexpr float kInf = std::numeric_limits<float>::infinity();
    NegativePolicy m_policy;
    bool m_faces;
    NegativePixels m_seen;
};

Error withPath(Error e, const std::string& path) {
    if (e.path.empty()) e.path = path;
    return e;
}

Result<OpenedEnv> openEnv(const EnvInputOptions& opt) {
    OpenedEnv env;
    if (opt.paths.empty()) return makeError(ErrorCode::InvalidArgument, "no input given");
    const bool faces = opt.paths.size() == 6;
    if (!faces && opt.paths.size() != 1) return makeError(ErrorCode::InvalidArgument, "give one input or six faces");
    for (const std::string& p : opt.paths) {
        auto r = openImage(p, opt.read);
        if (!r) return withPath(r.error(), p);
        env.readers.push_back(std::move(*r));
    }
    const ImageInfo& info = env.readers[0]->info();
    if (faces) {
        for (size_t k = 0; k < 6; ++k) {
            const ImageInfo& fi = env.readers[k]->info();
            if (fi.width != fi.height)
                return makeError(ErrorCode::InputInvalid,
                                 "cube face is " + std::to_string(fi.width) + "x" + std::to_string(fi.height) +
                                     ", faces must be square",
                                 fi.path);
            if (fi.width != info.width)
                return makeError(ErrorCode::InputInvalid,
                                 "cube face is " + std::to_string(fi.width) + "x" + std::to_string(fi.height) +
                                     " but the first face is " + std::to_string(info.width) + "x" +
                                     std::to_string(info.height) + "; all six faces must be equal",
                                 fi.path);
        }
        env.layout = EnvLayout{Layout::Faces, LatLongConvention::Gltf, info.width, info.height};
    } else if (opt.layout) {
        env.layout = EnvLayout{*opt.layout, LatLongConvention::Gltf, info.width, info.height};
        if (*opt.layout == Layout::Faces)
            return makeError(ErrorCode::InvalidArgument, "the faces layout needs six files, one per face", info.path);
        // A file that names its own convention keeps it unless --latlong-convention says otherwise.
        if (*opt.layout == Layout::LatLong) {
            if (info.hints.probe_convention == "openexr" ||
                (info.hints.probe_convention.empty() && info.hints.exr_envmap == 0))
                env.layout.convention = LatLongConvention::OpenExr;
        }
    } else {
        auto d = detectLayout(info.hints, info.width, info.height);
        if (!d) return withPath(d.error(), info.path);
        env.layout = *d;
    }
    // docs/conventions.md#environment-map-layouts: the option, else the engine's reading, else the
    // file's attributes, else gltf.
    FrameOptions frame = opt.frame;
    if (env.layout.layout == Layout::LatLong) {
        const bool file_says = !info.hints.probe_convention.empty() || info.hints.exr_envmap == 0;
        env.latlong_source = file_says ? LatLongSource::File : LatLongSource::Default;
        if (opt.convention) {
            env.latlong_source = LatLongSource::Option;
        } else if (opt.reading) {
            env.layout.convention = opt.reading->convention;
            frame.reading_yaw_deg = opt.reading->yaw_deg;
            env.latlong_source = LatLongSource::Engine;
        }
    }
    if (opt.convention) env.layout.convention = *opt.convention;
    env.transform = frameTransform(frame);
    Status st = validateLayout(env.layout);
    if (!st) return withPath(st.error(), info.path);

    // Colour: --colorspace wins; else EXR chromaticities; else the reader's colour space.
    Result<std::unique_ptr<ColorConverter>> conv = makeError(ErrorCode::InvalidArgument, "");
    const std::string& named = !opt.colorspace.empty() ? opt.colorspace : info.colorspace;
    const bool builtin_same = !info.chromaticities && named == opt.working_space && std::getenv("OCIO") == nullptr &&
                              (named == "lin_rec709" || named == "ACEScg");
    if (builtin_same && opt.colorspace.empty()) {
        // The common case (a linear Rec.709 file in the default working space): the identity,
        // without building an OpenColorIO config and processor at start-up.
        env.colorspace = named;
    } else if (!opt.colorspace.empty()) {
        env.colorspace = opt.colorspace;
        conv = makeColorConverter(opt.colorspace, opt.working_space);
    } else if (info.chromaticities) {
        env.colorspace = colorspaceForChromaticities(*info.chromaticities);
        if (env.colorspace.empty()) env.colorspace = "chromaticities";
        conv = makeChromaticitiesConverter(*info.chromaticities, opt.working_space);
    } else {
        env.colorspace = info.colorspace;
        conv = makeColorConverter(info.colorspace, opt.working_space);
    }
    if (!builtin_same || !opt.colorspace.empty()) {
        if (!conv) return withPath(conv.error(), info.path);
        env.converter = std::move(*conv);
        if (env.converter->isIdentity()) env.converter.reset();  // nothing to apply per chunk
    }
    if (info.ldr)
        env.warnings.push_back("8/16-bit " + info.format +
                               " input is display-referred and clips bright sources (the sun): "
                               "use an HDR file (EXR, .hdr) for lighting");
    return env;
}

}  // namespace

namespace {

// The projection's coefficients, or its error, naming
// `nonfinite_path` (the file of the first non-finite texel).
Result<EnvProjection> withRadiance(EnvProjection out, Result<ShCoeffs> r, const std::string& nonfinite_path) {
    if (!r) {
        Error e = r.error();
        e.path = nonfinite_path;
        return e;
    }
    out.radiance = std::move(*r);
    return out;
}

// projectEnvironmentFile() with the sun extracted first (docs/sun.md): the whole map in memory.
Result<EnvProjection> projectWithoutSun(const EnvInputOptions& opt) {
    Result<EnvImage> img = readEnvironmentFile(opt);
    if (!img) return img.error();
    EnvProjection out;
    out.layout = img->layout;
    out.info = img->info;
    out.colorspace = img->colorspace;
    out.warnings = img->warnings;
    out.transform = img->transform;
    out.latlong_source = img->latlong_source;
    out.negative = img->negative;
    Result<SunExtraction> x = extractSun(img->layout, img->rgb.data(), out.transform, *opt.sun);
    if (!x) return x.error();
    out.sun = x->sun;
    out.sun_reason = x->reason;
    img->rgb.clear();
    img->rgb.shrink_to_fit();
    Result<ShCoeffs> r = projectSh(img->layout, x->residual.data(), opt.project, out.transform, &out.stats);
    const int bad = std::min<int>(out.stats.first_nonfinite_image, int(opt.paths.size()) - 1);
    return withRadiance(std::move(out), std::move(r), opt.paths[size_t(bad)]);
}

}  // namespace

Result<EnvProjection> projectEnvironmentFile(const EnvInputOptions& opt) {
    if (opt.sun) return projectWithoutSun(opt);
    auto opened = openEnv(opt);
    if (!opened) return opened.error();
    OpenedEnv& env = *opened;
    EnvProjection out;
    out.layout = env.layout;
    out.info = env.readers[0]->info();
    out.colorspace = env.colorspace;
    out.warnings = env.warnings;
    out.transform = env.transform;
    out.latlong_source = env.latlong_source;

    const int w = env.layout.width, h = env.layout.height;
    const int images = imageCount(env.layout);
    const long long total = (long long)images * h;
    // Rows per read: EXR 64 (4 ZIP blocks: work for OpenEXR's own threads in each call), in a
    // ring of two reads. Everything else is decoded by libprobe, 2 rows per read in a ring of 16
    // rows: few rows in flight (first-touching a page is expensive), yet enough slack that the
    // decoder rarely finds the ring full (a ring of 8 made the 4096x2048 .hdr 8% slower). The
    // result does not depend on any of this: rows reach the projector in order, whatever the
    // batches.
    const bool exr = out.info.format == "exr";
    // Threads: while the decoder is the slower stage (the projection had to wait for its rows, or
    // they are the first), the projection leaves it one core; while the projection is the slower
    // one it takes all, if the batch is big enough to pay for the worker pool (kParallelPixels:
    // ~1 ms of projection; starting oneTBB costs about as much). Either way the result is the same
    // (ShProjector is deterministic for any thread count).
    constexpr long long kParallelPixels = 1 << 18;
    const int threads = resolvedThreads(opt.project.exec);
    // Decode on the calling thread, 8 rows at a time, for --threads 1 and for small non-EXR
    // images: below about 2^20 pixels a decoder thread does not pay for itself (docs/performance.md:
    // starting it, and the second vCPU of a small VM, cost more than the overlap saves). EXR
    // keeps the thread: OpenEXR's own pool does the decoding and the projection overlaps it.
    constexpr long long kInlinePixels = 1 << 20;
    const bool inline_decode = threads == 1 || (!exr && (long long)w * total < kInlinePixels);
    const size_t step = opt.chunk_rows > 0 ? size_t(opt.chunk_rows) : exr ? 64 : inline_decode ? 8 : 2;
    const size_t cap = opt.chunk_rows > 0 || exr ? 2 * step : std::max<size_t>(16, 2 * step);
    RowPipe pipe(
        size_t(total), size_t(h), size_t(w) * 3, step, cap,
        [&](size_t r, size_t n, float* dst) { return env.readers[r / h]->readRows(int(r % h), int(n), dst); },
        inline_decode);
    ShProjector proj(env.layout, opt.project);  // its tables are built while the first rows decode
    NegativeFilter negative(opt.negative, env.layout);
    for (size_t r = 0; r < size_t(total);) {
        float* rows = nullptr;
        size_t n = 0;
        bool waited = false;
        Status st = pipe.next(r, rows, n, waited);
        if (!st) return withPath(st.error(), env.readers[r / h]->info().path);
        const int image = int(r / h), y = int(r % h);
        if (env.converter) env.converter->apply(rows, (long long)w * n);
        st = negative.apply(image, y, int(n), w, rows, env.readers[size_t(image)]->info().path);
        if (!st) return st.error();
        const bool small = (long long)w * n < kParallelPixels;
        proj.setThreads(waited || r == 0 || small ? std::max(1, threads - 1) : threads);
        proj.addRows(image, y, int(n), rows);
        r += n;
        pipe.consumed(r);
        if (opt.project.exec.progress) opt.project.exec.progress((long long)r, total);
    }
    auto r = proj.finish(out.transform);
    out.stats = proj.stats();
    out.negative = negative.seen();
    if (std::string warning = negative.warning(env.layout); !warning.empty())
        out.warnings.push_back(std::move(warning));
    const std::string bad = env.readers[out.stats.first_nonfinite_image]->info().path;
    return withRadiance(std::move(out), std::move(r), bad);
}

Result<EnvImage> readEnvironmentFile(const EnvInputOptions& opt, const std::function<Status(const EnvLayout&)>& check) {
    auto opened = openEnv(opt);
    if (!opened) return opened.error();
    OpenedEnv& env = *opened;
    if (check) PROBE_TRY(check(env.layout));
    EnvImage out;
    out.layout = env.layout;
    out.info = env.readers[0]->info();
    out.colorspace = env.colorspace;
    out.warnings = env.warnings;
    out.transform = env.transform;
    out.latlong_source = env.latlong_source;
    const int w = env.layout.width, h = env.layout.height;
    out.rgb.resize(size_t(imageCount(env.layout)) * w * h * 3);
    NegativeFilter negative(opt.negative, env.layout);
    for (int im = 0; im < imageCount(env.layout); ++im) {
        float* dst = out.rgb.data() + size_t(im) * w * h * 3;
        const std::string& path = env.readers[size_t(im)]->info().path;
        Status st = env.readers[size_t(im)]->readRows(0, h, dst);
        if (!st) return withPath(st.error(), path);
        if (env.converter) env.converter->apply(dst, (long long)w * h);
        PROBE_TRY(negative.apply(im, 0, h, w, dst, path));
    }
    out.negative = negative.seen();
    if (std::string warning = negative.warning(env.layout); !warning.empty())
        out.warnings.push_back(std::move(warning));
    return out;
}

std::string negativeWarning(const NegativePixels& n, const EnvLayout& layout) {
    if (n.count == 0) return {};
    return std::to_string(n.count) + " pixel(s) have a negative value, the first at " +
           NegativeFilter::position(n, layout.layout == Layout::Faces) + "; kept as they are";
}

}  // namespace probe
