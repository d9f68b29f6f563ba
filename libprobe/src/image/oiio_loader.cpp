// SPDX-License-Identifier: Apache-2.0
// Loads the probe_oiio plugin on first use (plugin_loader.h) and wraps its C ABI in an ImageReader.
#include "image/oiio_loader.h"

#include "core/plugin_loader.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <dlfcn.h>

namespace probe::detail {

namespace {

struct Plugin {
    void* lib = nullptr;
    ProbeOiioOpenFn open = nullptr;
    ProbeOiioReadRowsFn read_rows = nullptr;
    ProbeOiioCloseFn close = nullptr;
    ProbeOiioEncodePngFn encode_png = nullptr;
    std::string failure;  // why it did not load (when lib == nullptr)
};

std::mutex g_plugin_mutex;
Plugin* g_plugin = nullptr;  // loaded once, never unloaded (OIIO keeps threads and statics)

const Plugin& plugin() {
    std::lock_guard<std::mutex> lock(g_plugin_mutex);
    if (g_plugin) return *g_plugin;
    auto* pl = new Plugin;
    const PluginLoad load = loadPlugin(kOiioPluginName, [pl](void* lib) -> std::string {
        if (std::string why = checkPluginAbi(lib, "probe_oiio_abi_version", PROBE_OIIO_ABI_VERSION, "probe_oiio");
            !why.empty())
            return why;
        pl->open = reinterpret_cast<ProbeOiioOpenFn>(::dlsym(lib, "probe_oiio_open"));
        pl->read_rows = reinterpret_cast<ProbeOiioReadRowsFn>(::dlsym(lib, "probe_oiio_read_rows"));
        pl->close = reinterpret_cast<ProbeOiioCloseFn>(::dlsym(lib, "probe_oiio_close"));
        pl->encode_png = reinterpret_cast<ProbeOiioEncodePngFn>(::dlsym(lib, "probe_oiio_encode_png"));
        if (!pl->open || !pl->read_rows || !pl->close || !pl->encode_png) return "not a probe_oiio plugin";
        return {};
    });
    pl->lib = load.lib;
    pl->failure = load.failure;
    g_plugin = pl;
    return *pl;
}

// A short name for messages, from the magic bytes or else the extension.
std::string formatGuess(const std::string& path) {
    unsigned char m[8] = {};
    if (FILE* f = std::fopen(path.c_str(), "rb")) {
        const size_t n = std::fread(m, 1, sizeof(m), f);
        std::fclose(f);
        if (n >= 4 && std::memcmp(m, "\x89PNG", 4) == 0) return "PNG";
        if (n >= 3 && m[0] == 0xff && m[1] == 0xd8 && m[2] == 0xff) return "JPEG";
        if (n >= 4 && (std::memcmp(m, "II*\0", 4) == 0 || std::memcmp(m, "MM\0*", 4) == 0)) return "TIFF";
        if (n >= 4 && std::memcmp(m, "DDS ", 4) == 0) return "DDS";
    }
    const size_t dot = path.rfind('.');
    if (dot != std::string::npos && path.find('/', dot) == std::string::npos && dot + 1 < path.size()) {
        std::string ext = path.substr(dot + 1);
        for (char& c : ext) c = char(std::toupper((unsigned char)c));
        return ext + " files";
    }
    return "this file";
}

bool claimsOwnFormat(const std::string& path) {
    const size_t dot = path.rfind('.');
    if (dot == std::string::npos) return false;
    std::string ext = path.substr(dot + 1);
    for (char& c : ext) c = char(std::tolower((unsigned char)c));
    return ext == "exr" || ext == "hdr" || ext == "pic" || ext == "rgbe" || ext == "pfm";
}

constexpr const char* kUnrecognised = "not an EXR, Radiance HDR or PFM file, and no other reader recognises it";

class OiioReader final : public ImageReader {
public:
    OiioReader(const Plugin& pl, void* handle, ImageInfo info) : m_pl(pl), m_handle(handle) {
        m_info = std::move(info);
    }
    ~OiioReader() override { m_pl.close(m_handle); }
    OiioReader(const OiioReader&) = delete;
    OiioReader& operator=(const OiioReader&) = delete;

    Status readRows(int y0, int count, float* out) override {
        if (y0 < 0 || count <= 0 || (long long)y0 + count > m_info.height)
            return makeError(ErrorCode::InvalidArgument, "rows outside the image", m_info.path);
        char err[512] = {};
        if (m_pl.read_rows(m_handle, y0, count, out, err, sizeof(err)) != 0)
            return makeError(ErrorCode::InputUnreadable,
                             std::string("truncated or corrupt ") + m_info.format.substr(5) + " (" + err + ")",
                             m_info.path);
        return {};
    }

private:
    const Plugin& m_pl;
    void* m_handle;
};

}  // namespace

std::vector<std::string> oiioPluginCandidates() { return pluginCandidates(kOiioPluginName); }

bool oiioPluginLoaded() {
    std::lock_guard<std::mutex> lock(g_plugin_mutex);
    return g_plugin && g_plugin->lib;
}

Result<std::unique_ptr<ImageReader>> openOiioReader(const std::string& path, const ReadOptions& opt) {
    const Plugin& pl = plugin();
    if (!pl.lib) {
        if (claimsOwnFormat(path)) return makeError(ErrorCode::InputUnreadable, kUnrecognised, path);
        return makeError(ErrorCode::NotBuilt,
                         "reading " + formatGuess(path) + " needs the probe_oiio plugin, which was not found (" +
                             pl.failure + "; set PROBE_PLUGIN_PATH)",
                         path);
    }
    ProbeOiioInfo oi{};
    char err[512] = {};
    void* handle = pl.open(path.c_str(), &oi, err, sizeof(err));
    if (!handle) {
        std::string e(err);
        return makeError(ErrorCode::InputUnreadable,
                         e.empty() ? std::string(kUnrecognised) : std::string(kUnrecognised) + " (" + e + ")", path);
    }
    const long long w = oi.width, h = oi.height;
    if (w <= 0 || h <= 0 || w * h > opt.max_pixels) {
        pl.close(handle);
        if (w <= 0 || h <= 0)
            return makeError(ErrorCode::InputInvalid,
                             "image is " + std::to_string(w) + "x" + std::to_string(h) + " pixels", path);
        return makeError(ErrorCode::InputInvalid,
                         "image is " + std::to_string(w) + "x" + std::to_string(h) + " = " + std::to_string(w * h) +
                             " pixels, more than the limit of " + std::to_string(opt.max_pixels),
                         path, ErrorHint::MaxPixels);
    }
    ImageInfo info;
    info.path = path;
    oi.format[sizeof(oi.format) - 1] = '\0';
    oi.textureformat[sizeof(oi.textureformat) - 1] = '\0';
    info.format = std::string("oiio:") + oi.format;
    info.width = oi.width;
    info.height = oi.height;
    info.file_channels = oi.file_channels;
    info.ldr = oi.ldr != 0;
    if (info.ldr) info.colorspace = "srgb_texture";  // linearised by the caller (color.h)
    info.hints.textureformat = oi.textureformat;
    info.hints.dds_cubemap = oi.dds_cubemap != 0;
    return std::unique_ptr<ImageReader>(std::make_unique<OiioReader>(pl, handle, std::move(info)));
}

Result<std::vector<uint8_t>> encodeOiioPng(int width, int height, int channels, int bits, const void* pixels) {
    if (width <= 0 || height <= 0 || width > 65536 || height > 65536 || channels < 1 || channels > 4 ||
        (bits != 8 && bits != 16))
        return makeError(ErrorCode::InvalidArgument, "a PNG needs 1..65536 pixels across, 1..4 channels, 8 or 16 bits");
    const Plugin& pl = plugin();
    if (!pl.lib)
        return makeError(ErrorCode::NotBuilt, "writing PNG needs the probe_oiio plugin, which was not found (" +
                                                  pl.failure + "; set PROBE_PLUGIN_PATH)");
    size_t size = 0;
    char err[512] = {};
    void* buf = pl.encode_png(width, height, channels, bits, pixels, &size, err, sizeof(err));
    if (!buf) return makeError(ErrorCode::OutputFailed, std::string("cannot encode the PNG (") + err + ")");
    std::vector<uint8_t> out(static_cast<uint8_t*>(buf), static_cast<uint8_t*>(buf) + size);
    std::free(buf);
    return out;
}

}  // namespace probe::detail
