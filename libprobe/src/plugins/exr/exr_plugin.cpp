// SPDX-License-Identifier: Apache-2.0
// probe_exr: the OpenEXR writer and streaming reader, built as a MODULE and dlopen()ed by
// exr_io.cpp on first use (the only libprobe file that includes OpenEXR). Every OpenEXR/Iex
// exception is caught here and turned into a probe::Error; none crosses the seam (exr_plugin.h).
#include "image/exr_plugin.h"

#include <cstring>
#include <algorithm>
#include <cstdlib>
#include <exception>
#include <iterator>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <ImathMatrix.h>
#include <ImfAttribute.h>
#include <ImfChannelList.h>
#include <ImfEnvmapAttribute.h>
#include <ImfFrameBuffer.h>
#include <ImfChromaticitiesAttribute.h>
#include <ImfHeader.h>
#include <ImfInputPart.h>
#include <ImfMultiPartInputFile.h>
#include <ImfPartType.h>
#include <ImfThreading.h>
#include <ImfMatrixAttribute.h>
#include <ImfOutputFile.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>

#include <glm/gtc/type_ptr.hpp>

namespace probe {

namespace detail {

namespace {

// OpenEXR's codec for each ExrCompression, in enum order (exr_image.h).
constexpr Imf::Compression kImfCompression[] = {
    Imf::NO_COMPRESSION,    Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION, Imf::ZIP_COMPRESSION,  Imf::PIZ_COMPRESSION,
    Imf::PXR24_COMPRESSION, Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION, Imf::DWAA_COMPRESSION, Imf::DWAB_COMPRESSION};
static_assert(std::size(kImfCompression) == kExrCompressionNames.size());

// OpenEXR's thread pool for reading and writing: `requested` threads, 0 = one per core.
int useThreads(int requested) {
    const int threads = requested > 0 ? requested : int(std::max(1u, std::thread::hardware_concurrency()));
    if (Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
    return threads;
}

Status writeExrImpl(const std::string& path, const ExrImage& image) {
    try {
        Imf::Header header(image.width, image.height);
        header.compression() = kImfCompression[std::size_t(image.compression)];  // range checked by exr_io.cpp
        for (const auto& [name, value] : image.string_attributes) header.insert(name, Imf::StringAttribute(value));
        for (const auto& [name, value] : image.float_attributes) header.insert(name, Imf::FloatAttribute(value));
        for (const auto& [name, value] : image.m44f_attributes) {
            // glm is column-major and Imath uses row vectors (v * M): the same 16 floats in the
            // same order are the same transform (NOTES-deps.md, "EXR attributes").
            Imath::M44f m;
            std::memcpy(&m.x[0][0], glm::value_ptr(value), sizeof(float) * 16);
            header.insert(name, Imf::M44fAttribute(m));
        }
        if (image.envmap >= 0) Imf::addEnvmap(header, Imf::Envmap(image.envmap));

        Imf::FrameBuffer fb;
        for (size_t c = 0; c < image.channel_names.size(); ++c) {
            header.channels().insert(image.channel_names[c], Imf::Channel(Imf::FLOAT));
            // The data window starts at (0, 0), so the base pointer is the first pixel.
            fb.insert(image.channel_names[c], Imf::Slice(Imf::FLOAT, (char*)image.data[c].data(), sizeof(float),
                                                         sizeof(float) * size_t(image.width)));
        }
        // Line blocks are compressed on OpenEXR's global pool (docs/shadowbake.md#compression).
        Imf::OutputFile file(path.c_str(), header,
                             image.threads >= 0 ? useThreads(image.threads) : Imf::globalThreadCount());
        file.setFrameBuffer(fb);
        file.writePixels(image.height);
    } catch (const std::exception& ex) {
        return makeError(ErrorCode::OutputFailed, std::string("cannot write: ") + ex.what(), path);
    } catch (...) {
        return makeError(ErrorCode::OutputFailed, "cannot write: unknown OpenEXR error", path);
    }
    return {};
}

// The channels one reader delivers: three names for R, G, B (a grey channel is read into R and
// replicated).
struct ChannelChoice {
    std::string r, g, b;
    bool grey = false;
    std::string label;  // for messages: "R,G,B", "diffuse.R,G,B", "Y"
};

bool hasChannel(const Imf::ChannelList& cl, const std::string& name) { return cl.findChannel(name) != nullptr; }

// RGB of a layer ("" = the unnamed root layer), or its Y channel.
std::optional<ChannelChoice> layerChoice(const Imf::ChannelList& cl, const std::string& layer) {
    const std::string prefix = layer.empty() ? std::string() : layer + ".";
    if (hasChannel(cl, prefix + "R") && hasChannel(cl, prefix + "G") && hasChannel(cl, prefix + "B"))
        return ChannelChoice{prefix + "R", prefix + "G", prefix + "B", false, prefix + "R,G,B"};
    if (hasChannel(cl, prefix + "Y")) return ChannelChoice{prefix + "Y", {}, {}, true, prefix + "Y"};
    return std::nullopt;
}

// Default: the root R,G,B (or Y), else the first layer (alphabetical, as EXR sorts channels)
// with R,G,B (or Y).
std::optional<ChannelChoice> defaultChoice(const Imf::ChannelList& cl) {
    if (auto c = layerChoice(cl, "")) return c;
    std::set<std::string> layers;
    cl.layers(layers);
    for (const auto& l : layers)
        if (auto c = layerChoice(cl, l)) return c;
    return std::nullopt;
}

std::string channelNames(const Imf::ChannelList& cl) {
    std::string s;
    for (auto it = cl.begin(); it != cl.end(); ++it) {
        if (!s.empty()) s += ",";
        s += it.name();
        if (s.size() > 200) return s + ",...";
    }
    return s.empty() ? "none" : s;
}

class ExrReader final : public ImageReader {
public:
    ExrReader(std::unique_ptr<Imf::MultiPartInputFile> file, int part, ChannelChoice choice, Imath::Box2i dw,
              ImageInfo info)
        : m_file(std::move(file)), m_part(*m_file, part), m_choice(std::move(choice)), m_dw(dw) {
        m_info = std::move(info);
    }

    Status readRows(int y0, int count, float* out) override {
        if (y0 < 0 || count <= 0 || (long long)y0 + count > m_info.height)
            return makeError(ErrorCode::InvalidArgument,
                             "rows " + std::to_string(y0) + "+" + std::to_string(count) +
                                 " outside the image (height " + std::to_string(m_info.height) + ")",
                             m_info.path);
        const size_t w = size_t(m_info.width);
        try {
            // The frame buffer points straight into `out`: Slice::Make offsets the base pointer
            // so that data-window pixel (min.x, min.y + y0) lands on out[0]. The reader itself
            // holds no pixel memory (OpenEXR keeps one line buffer / tile row).
            const Imath::V2i origin(m_dw.min.x, m_dw.min.y + y0);
            const size_t xs = 3 * sizeof(float);
            const size_t ys = xs * w;
            Imf::FrameBuffer fb;
            fb.insert(m_choice.r, Imf::Slice::Make(Imf::FLOAT, out, origin, int64_t(w), count, xs, ys));
            if (!m_choice.grey) {
                fb.insert(m_choice.g, Imf::Slice::Make(Imf::FLOAT, out + 1, origin, int64_t(w), count, xs, ys));
                fb.insert(m_choice.b, Imf::Slice::Make(Imf::FLOAT, out + 2, origin, int64_t(w), count, xs, ys));
            }
            m_part.setFrameBuffer(fb);
            m_part.readPixels(origin.y, origin.y + count - 1);
        } catch (const std::exception& ex) {
            return makeError(ErrorCode::InputUnreadable,
                             std::string("truncated or corrupt EXR (") + oneLine(ex.what(), m_info.path) + ")",
                             m_info.path);
        } catch (...) {
            return makeError(ErrorCode::InputUnreadable, "truncated or corrupt EXR", m_info.path);
        }
        if (m_choice.grey) {
            for (size_t i = 0; i < w * size_t(count); ++i) out[3 * i + 1] = out[3 * i + 2] = out[3 * i];
        }
        return {};
    }

    // OpenEXR's message on one line, without the quoted path and the "Cannot read image file."
    // prefix
    // (Error::path carries the file; the message does not repeat it).
    static std::string oneLine(std::string s, const std::string& path) {
        for (char& c : s)
            if (c == '\n' || c == '\r') c = ' ';
        const std::string quoted = " \"" + path + "\"";
        for (size_t at; !path.empty() && (at = s.find(quoted)) != std::string::npos;) s.erase(at, quoted.size());
        for (const char* prefix : {"Cannot read image file. ", "Cannot open image file. "})
            if (s.rfind(prefix, 0) == 0) s.erase(0, std::strlen(prefix));
        while (!s.empty() && (s.back() == ' ' || s.back() == '.')) s.pop_back();
        return s;
    }

private:
    std::unique_ptr<Imf::MultiPartInputFile> m_file;
    Imf::InputPart m_part;
    ChannelChoice m_choice;
    Imath::Box2i m_dw;
};

struct PartChoice {
    int part = -1;
    ChannelChoice channels;
};

// Resolves ReadOptions::channels: "" (first part with an RGB(A)/Y set), "part:N", a part name,
// or a layer name (searched in every part).
Result<PartChoice> choosePart(const Imf::MultiPartInputFile& file, const std::string& want, const std::string& path) {
    const int parts = file.parts();
    auto isImagePart = [&](int p) {
        const Imf::Header& h = file.header(p);
        return !h.hasType() || h.type() == Imf::SCANLINEIMAGE || h.type() == Imf::TILEDIMAGE;
    };
    if (want.empty()) {
        for (int p = 0; p < parts; ++p)
            if (isImagePart(p))
                if (auto c = defaultChoice(file.header(p).channels())) return PartChoice{p, *c};
        return makeError(ErrorCode::InputInvalid,
                         "no R,G,B or Y channels (channels: " + channelNames(file.header(0).channels()) + ")", path,
                         ErrorHint::Channels);
    }
    if (want.rfind("part:", 0) == 0) {
        const std::string num = want.substr(5);
        char* end = nullptr;
        long p = std::strtol(num.c_str(), &end, 10);
        if (num.empty() || *end != '\0' || p < 0 || p >= parts)
            return makeError(
                ErrorCode::InputInvalid,
                "layer or part '" + want + "': the file has " + std::to_string(parts) + " part(s), numbered from 0",
                path, ErrorHint::Channels);
        if (!isImagePart(int(p)))
            return makeError(ErrorCode::Unsupported, "part " + num + " holds deep data, which is not supported", path);
        if (auto c = defaultChoice(file.header(int(p)).channels())) return PartChoice{int(p), *c};
        return makeError(ErrorCode::InputInvalid,
                         "part " + num + " has no R,G,B or Y channels (channels: " +
                             channelNames(file.header(int(p)).channels()) + ")",
                         path);
    }
    // A part name?
    for (int p = 0; p < parts; ++p) {
        const Imf::Header& h = file.header(p);
        if (h.hasName() && h.name() == want && isImagePart(p))
            if (auto c = defaultChoice(h.channels())) return PartChoice{p, *c};
    }
    // A layer name, or a single channel name (read as grey).
    for (int p = 0; p < parts; ++p) {
        if (!isImagePart(p)) continue;
        const Imf::ChannelList& cl = file.header(p).channels();
        if (auto c = layerChoice(cl, want)) return PartChoice{p, *c};
        if (hasChannel(cl, want)) return PartChoice{p, ChannelChoice{want, {}, {}, true, want}};
    }
    return makeError(ErrorCode::InputInvalid,
                     "layer or part '" + want + "': no such layer, part or channel (channels: " +
                         channelNames(file.header(0).channels()) + ")",
                     path, ErrorHint::Channels);
}

Result<std::unique_ptr<ImageReader>> openExrImpl(const std::string& path, const ReadOptions& opt) {
    const int threads = useThreads(opt.threads);

    auto file = std::make_unique<Imf::MultiPartInputFile>(path.c_str(), threads);
    auto chosen = choosePart(*file, opt.channels, path);
    if (!chosen) return chosen.error();
    const Imf::Header& h = file->header(chosen->part);

    // Dimensions, from the header, before anything is allocated.
    const Imath::Box2i dw = h.dataWindow();
    const long long w = (long long)dw.max.x - dw.min.x + 1;
    const long long hh = (long long)dw.max.y - dw.min.y + 1;
    if (w <= 0 || hh <= 0)
        return makeError(ErrorCode::InputInvalid,
                         "image has an empty data window (" + std::to_string(w) + "x" + std::to_string(hh) + ")", path);
    if (w > (1LL << 31) - 1 || hh > (1LL << 31) - 1 || w * hh > opt.max_pixels)
        return makeError(ErrorCode::InputInvalid,
                         "image is " + std::to_string(w) + "x" + std::to_string(hh) + " = " + std::to_string(w * hh) +
                             " pixels, more than the limit of " + std::to_string(opt.max_pixels),
                         path, ErrorHint::MaxPixels);
    for (const std::string* name : {&chosen->channels.r, &chosen->channels.g, &chosen->channels.b}) {
        if (name->empty()) continue;
        const Imf::Channel* ch = h.channels().findChannel(*name);
        if (ch && (ch->xSampling != 1 || ch->ySampling != 1))
            return makeError(ErrorCode::Unsupported, "channel " + *name + " is subsampled, which is not supported",
                             path);
    }

    ImageInfo info;
    info.path = path;
    info.format = "exr";
    info.width = int(w);
    info.height = int(hh);
    for (auto it = h.channels().begin(); it != h.channels().end(); ++it) ++info.file_channels;
    if (Imf::hasEnvmap(h)) {
        const int e = int(Imf::envmap(h));
        info.hints.exr_envmap = (e == 0 || e == 1) ? e : -1;
    }
    if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("probe:layout"))
        info.hints.probe_layout = a->value();
    if (const auto* a = h.findTypedAttribute<Imf::StringAttribute>("probe:latlongConvention"))
        info.hints.probe_convention = a->value();
    for (auto it = h.begin(); it != h.end(); ++it)
        if (const auto* a = dynamic_cast<const Imf::StringAttribute*>(&it.attribute()))
            info.string_attributes[it.name()] = a->value();
    if (Imf::hasChromaticities(h)) {
        const Imf::Chromaticities& c = Imf::chromaticities(h);
        info.chromaticities =
            std::array<float, 8>{c.red.x, c.red.y, c.green.x, c.green.y, c.blue.x, c.blue.y, c.white.x, c.white.y};
    }
    const int part = chosen->part;
    return std::unique_ptr<ImageReader>(
        std::make_unique<ExrReader>(std::move(file), part, std::move(chosen->channels), dw, std::move(info)));
}

Result<std::unique_ptr<ImageReader>> openExrReaderImpl(const std::string& path, const ReadOptions& opt) {
    try {
        return openExrImpl(path, opt);
    } catch (const std::exception& ex) {
        return makeError(ErrorCode::InputUnreadable,
                         std::string("truncated or corrupt EXR (") + ExrReader::oneLine(ex.what(), path) + ")", path);
    } catch (...) {
        return makeError(ErrorCode::InputUnreadable, "truncated or corrupt EXR", path);
    }
}

constexpr ExrApi kApi{PROBE_EXR_ABI_VERSION, kPluginBuildId, writeExrImpl, openExrReaderImpl};

}  // namespace

}  // namespace detail

}  // namespace probe

extern "C" {

__attribute__((visibility("default"))) int probe_exr_abi_version(void) { return PROBE_EXR_ABI_VERSION; }

__attribute__((visibility("default"))) const probe::detail::ExrApi* probe_exr_api(void) { return &probe::detail::kApi; }
}
