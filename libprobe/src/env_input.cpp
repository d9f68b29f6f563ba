// SPDX-License-Identifier: Apache-2.0
#include <probe/env_input.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <memory>

#include <probe/color.h>

namespace probe {

namespace {

struct OpenedEnv {
    std::vector<std::unique_ptr<ImageReader>> readers;
    EnvLayout layout;
    std::unique_ptr<ColorConverter> converter;
    std::string colorspace;
    std::vector<std::string> warnings;
};

// Decodes chunks 0..count-1 in order on a thread of its own, into two buffers, at most one
// chunk ahead of the consumer. The consumer takes chunk k with take(k) and hands its buffer
// back with release(); the second buffer is allocated by the consumer (second()) while the
// first chunk decodes. The consumer spins briefly before it sleeps: chunks are short (a few
// hundred microseconds), and a sleeping consumer would make the decoder, the bottleneck, pay
// for a futex wake-up per chunk. Inline mode (one thread): take(k) decodes chunk k itself.
class ChunkDecoder {
public:
    using ReadFn = std::function<Status(size_t k, float* out)>;

    ChunkDecoder(size_t count, size_t floats, ReadFn read, bool inline_mode)
        : m_count(count), m_floats(floats), m_read(std::move(read)), m_inline(inline_mode) {
        m_bufs[0].resize(floats);
        if (!m_inline) m_thread = std::thread([this] { run(); });
    }
    ~ChunkDecoder() {
        if (m_inline) return;
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            m_stop = true;
        }
        m_cv.notify_all();
        m_thread.join();
    }
    ChunkDecoder(const ChunkDecoder&) = delete;
    ChunkDecoder& operator=(const ChunkDecoder&) = delete;

    /// Allocates the second buffer and lets the decoder use it.
    void second() {
        if (m_inline) return;
        m_bufs[1].resize(m_floats);
        release();
    }
    /// Waits for chunk k (taken in order); `waited` tells whether it was not decoded yet.
    Status take(size_t k, float*& data, bool& waited) {
        if (m_inline) {
            waited = true;
            data = m_bufs[0].data();
            return m_read(k, data);
        }
        waited = m_ready.load(std::memory_order_acquire) <= k;
        if (waited) {
            const auto deadline = std::chrono::steady_clock::now() + kSpin;
            for (unsigned i = 1; m_ready.load(std::memory_order_acquire) <= k; ++i) {
#if defined(__x86_64__) || defined(__i386__)
                __builtin_ia32_pause();
#endif
                if (i % 64 == 0 && std::chrono::steady_clock::now() > deadline) break;
            }
        }
        std::unique_lock<std::mutex> lock(m_mutex);
        m_cv.wait(lock, [&] { return m_decoded > k || m_failed; });
        if (m_decoded <= k) return m_error;
        data = m_bufs[k % 2].data();
        return Status();
    }
    /// The consumer is done with the buffer of its last chunk.
    void release() {
        if (m_inline) return;
        {
            std::lock_guard<std::mutex> lock(m_mutex);
            ++m_released;
        }
        m_cv.notify_all();
    }

private:
    static constexpr std::chrono::microseconds kSpin{200};

    void run() {
        for (size_t k = 0; k < m_count; ++k) {
            {
                std::unique_lock<std::mutex> lock(m_mutex);
                m_cv.wait(lock, [&] { return m_stop || k <= m_released; });
                if (m_stop) return;
            }
            Status st = m_read(k, m_bufs[k % 2].data());
            {
                std::lock_guard<std::mutex> lock(m_mutex);
                if (st) m_decoded = k + 1;
                else m_failed = true, m_error = st;
                // Also ends a spinning consumer's wait (on failure too: it then takes the lock).
                m_ready.store(st ? k + 1 : m_count + 1, std::memory_order_release);
            }
            m_cv.notify_all();
            if (!st) return;
        }
    }

    size_t m_count, m_floats;
    ReadFn m_read;
    bool m_inline;
    std::vector<float> m_bufs[2];
    std::mutex m_mutex;
    std::condition_variable m_cv;
    size_t m_decoded = 0;   // chunks [0, m_decoded) are ready
    size_t m_released = 0;  // the decoder may decode chunk k while k <= m_released
    bool m_failed = false, m_stop = false;
    Status m_error;
    std::atomic<size_t> m_ready{0};  // m_decoded (or past the end on failure), for spinning
    std::thread m_thread;            // last: started once everything above exists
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
                return makeError(ErrorCode::InputInvalid, "cube face is " + std::to_string(fi.width) + "x" +
                                                              std::to_string(fi.height) + ", faces must be square", fi.path);
            if (fi.width != info.width)
                return makeError(ErrorCode::InputInvalid, "cube face is " + std::to_string(fi.width) + "x" + std::to_string(fi.height) +
                                                              " but the first face is " + std::to_string(info.width) + "x" +
                                                              std::to_string(info.height) + "; all six faces must be equal", fi.path);
        }
        env.layout = EnvLayout{Layout::Faces, LatLongConvention::Gltf, info.width, info.height};
    } else if (opt.layout) {
        env.layout = EnvLayout{*opt.layout, LatLongConvention::Gltf, info.width, info.height};
        if (*opt.layout == Layout::Faces)
            return makeError(ErrorCode::InvalidArgument, "--layout faces needs --faces with six files", info.path);
        // A file that names its own convention keeps it unless --latlong-convention says otherwise.
        if (*opt.layout == Layout::LatLong) {
            if (info.hints.probe_convention == "openexr" || (info.hints.probe_convention.empty() && info.hints.exr_envmap == 0))
                env.layout.convention = LatLongConvention::OpenExr;
        }
    } else {
        auto d = detectLayout(info.hints, info.width, info.height);
        if (!d) return withPath(d.error(), info.path);
        env.layout = *d;
    }
    if (opt.convention) env.layout.convention = *opt.convention;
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
        env.warnings.push_back("8/16-bit " + info.format + " input is display-referred and clips bright sources (the sun): "
                               "use an HDR file (EXR, .hdr) for lighting");
    return env;
}

}  // namespace

Result<std::vector<std::string>> expandFaces(const std::string& faces) {
    std::vector<std::string> out;
    const size_t pct = faces.find("%s");
    if (pct != std::string::npos) {
        if (faces.find("%s", pct + 2) != std::string::npos)
            return makeError(ErrorCode::InvalidArgument, "--faces pattern must contain exactly one %s");
        for (const char* f : {"px", "nx", "py", "ny", "pz", "nz"}) out.push_back(faces.substr(0, pct) + f + faces.substr(pct + 2));
        return out;
    }
    size_t start = 0;
    while (true) {
        const size_t comma = faces.find(',', start);
        out.push_back(faces.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
        if (comma == std::string::npos) break;
        start = comma + 1;
    }
    if (out.size() != 6)
        return makeError(ErrorCode::InvalidArgument, "--faces needs six comma-separated files (+X,-X,+Y,-Y,+Z,-Z) or a pattern with %s; got " +
                                                         std::to_string(out.size()));
    for (const auto& f : out)
        if (f.empty()) return makeError(ErrorCode::InvalidArgument, "--faces has an empty file name");
    return out;
}

Result<EnvProjection> projectEnvironmentFile(const EnvInputOptions& opt) {
    auto opened = openEnv(opt);
    if (!opened) return opened.error();
    OpenedEnv& env = *opened;
    EnvProjection out;
    out.layout = env.layout;
    out.info = env.readers[0]->info();
    out.colorspace = env.colorspace;
    out.warnings = env.warnings;
    out.transform = frameTransform(opt.frame);

    const int w = env.layout.width, h = env.layout.height;
    // Chunk rows: EXR in 64-row reads (4 ZIP blocks: work for OpenEXR's threads in each call);
    // everything else in 8 (least memory in flight, which matters because first-touching a page
    // is expensive, while a chunk still takes long enough to hide the hand-over). The result
    // does not depend on the chunking (rows reach the projector in order).
    const int chunk = opt.chunk_rows > 0 ? opt.chunk_rows : (out.info.format == "exr" ? 64 : 8);
    // The chunks in reading order; chunk k+1 is decoded on another thread while chunk k is
    // converted and projected (the projection order, hence the result, is unchanged).
    struct Chunk {
        int image, y, count;
    };
    std::vector<Chunk> chunks;
    for (int im = 0; im < imageCount(env.layout); ++im)
        for (int y = 0; y < h; y += chunk) chunks.push_back({im, y, std::min(chunk, h - y)});
    const long long total = (long long)imageCount(env.layout) * h;
    long long done = 0;
    // Threads: while the decoder is the slower stage (the projection had to wait for its chunk),
    // the projection leaves it one core; while the projection is the slower one it takes all,
    // if the chunk is big enough to pay for the worker pool (kParallelChunkPixels: ~1 ms of
    // projection; starting oneTBB costs about as much). Either way the result is the same
    // (ShProjector is deterministic for any thread count).
    constexpr long long kParallelChunkPixels = 1 << 18;
    const int threads = resolvedThreads(opt.project.exec);
    // Decode on the calling thread for --threads 1, and for small non-EXR images: below about
    // 2^20 pixels the decoder thread, its second buffer and the hand-overs cost more than the
    // overlap saves (1024x512 .hdr: 13.1 ms threaded, 11.7 ms inline, whole process). EXR keeps
    // the thread: OpenEXR's own pool does the decoding and the projection overlaps it.
    constexpr long long kInlinePixels = 1 << 20;
    const bool inline_decode =
        threads == 1 || (out.info.format != "exr" && (long long)w * h * imageCount(env.layout) < kInlinePixels);
    ChunkDecoder decoder(chunks.size(), size_t(w) * chunk * 3, [&](size_t k, float* dst) {
        const Chunk& c = chunks[k];
        return env.readers[c.image]->readRows(c.y, c.count, dst);
    }, inline_decode);
    // While the first chunk decodes: the projector's tables and the second buffer.
    ShProjector proj(env.layout, opt.project);
    decoder.second();
    for (size_t k = 0; k < chunks.size(); ++k) {
        float* buf = nullptr;
        bool waited = false;
        Status st = decoder.take(k, buf, waited);
        if (!st) return withPath(st.error(), env.readers[chunks[k].image]->info().path);
        const bool decoder_bound = waited || k == 0;
        const bool small = (long long)w * chunks[k].count < kParallelChunkPixels;
        const Chunk& c = chunks[k];
        if (env.converter) env.converter->apply(buf, (long long)w * c.count);
        proj.setThreads(decoder_bound || small ? std::max(1, threads - 1) : threads);
        proj.addRows(c.image, c.y, c.count, buf);
        decoder.release();
        done += c.count;
        if (opt.project.exec.progress) opt.project.exec.progress(done, total);
    }
    auto r = proj.finish(out.transform);
    out.stats = proj.stats();
    if (!r) {
        Error e = r.error();
        e.path = env.readers[out.stats.first_nonfinite_image]->info().path;
        return e;
    }
    out.radiance = std::move(*r);
    if (out.stats.negative_pixels > 0)
        out.warnings.push_back(std::to_string(out.stats.negative_pixels) + " pixel(s) have negative values (kept as they are)");
    return out;
}

Result<EnvImage> readEnvironmentFile(const EnvInputOptions& opt) {
    auto opened = openEnv(opt);
    if (!opened) return opened.error();
    OpenedEnv& env = *opened;
    EnvImage out;
    out.layout = env.layout;
    out.info = env.readers[0]->info();
    out.colorspace = env.colorspace;
    out.warnings = env.warnings;
    const int w = env.layout.width, h = env.layout.height;
    out.rgb.resize(size_t(imageCount(env.layout)) * w * h * 3);
    for (int im = 0; im < imageCount(env.layout); ++im) {
        float* dst = out.rgb.data() + size_t(im) * w * h * 3;
        Status st = env.readers[im]->readRows(0, h, dst);
        if (!st) return withPath(st.error(), env.readers[im]->info().path);
        if (env.converter) env.converter->apply(dst, (long long)w * h);
    }
    return out;
}

}  // namespace probe
