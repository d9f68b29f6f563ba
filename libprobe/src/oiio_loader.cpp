// SPDX-License-Identifier: Apache-2.0
// Loads the probe_oiio plugin on first use (dlopen) and wraps its C ABI in an ImageReader.
#include "oiio_loader.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <unistd.h>

namespace probe::detail {

namespace {

struct Plugin {
    void* lib = nullptr;
    ProbeOiioOpenFn open = nullptr;
    ProbeOiioReadRowsFn read_rows = nullptr;
    ProbeOiioCloseFn close = nullptr;
    std::string failure;  // why it did not load (when lib == nullptr)
};

std::mutex g_plugin_mutex;
Plugin* g_plugin = nullptr;  // loaded once, never unloaded (OIIO keeps threads and statics)

std::string directoryOf(const std::string& p) {
    const size_t slash = p.rfind('/');
    return slash == std::string::npos ? std::string(".") : p.substr(0, slash);
}

// Tries one candidate; on failure appends the reason to `why`.
bool tryLoad(const std::string& file, Plugin& pl, std::string& why) {
    if (::access(file.c_str(), F_OK) != 0) return false;
    void* lib = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        const char* e = ::dlerror();
        why += "; " + file + ": " + (e ? e : "dlopen failed");
        return false;
    }
    auto version = reinterpret_cast<ProbeOiioAbiVersionFn>(::dlsym(lib, "probe_oiio_abi_version"));
    auto open = reinterpret_cast<ProbeOiioOpenFn>(::dlsym(lib, "probe_oiio_open"));
    auto read_rows = reinterpret_cast<ProbeOiioReadRowsFn>(::dlsym(lib, "probe_oiio_read_rows"));
    auto close = reinterpret_cast<ProbeOiioCloseFn>(::dlsym(lib, "probe_oiio_close"));
    if (!version || !open || !read_rows || !close) {
        why += "; " + file + ": not a probe_oiio plugin";
        ::dlclose(lib);
        return false;
    }
    if (version() != PROBE_OIIO_ABI_VERSION) {
        why += "; " + file + ": plugin ABI version " + std::to_string(version()) + ", expected " +
               std::to_string(PROBE_OIIO_ABI_VERSION);
        ::dlclose(lib);
        return false;
    }
    pl.lib = lib;
    pl.open = open;
    pl.read_rows = read_rows;
    pl.close = close;
    return true;
}

const Plugin& plugin() {
    std::lock_guard<std::mutex> lock(g_plugin_mutex);
    if (g_plugin) return *g_plugin;
    auto* pl = new Plugin;
    std::string why;
    std::string searched;
    for (const std::string& c : oiioPluginCandidates()) {
        searched += (searched.empty() ? "" : ", ") + c;
        if (tryLoad(c, *pl, why)) break;
    }
    if (!pl->lib) pl->failure = "searched " + searched + why;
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
    OiioReader(const Plugin& pl, void* handle, ImageInfo info) : m_pl(pl), m_handle(handle) { m_info = std::move(info); }
    ~OiioReader() override { m_pl.close(m_handle); }
    OiioReader(const OiioReader&) = delete;
    OiioReader& operator=(const OiioReader&) = delete;

    Status readRows(int y0, int count, float* out) override {
        if (y0 < 0 || count <= 0 || (long long)y0 + count > m_info.height)
            return makeError(ErrorCode::InvalidArgument, "rows outside the image", m_info.path);
        char err[512] = {};
        if (m_pl.read_rows(m_handle, y0, count, out, err, sizeof(err)) != 0)
            return makeError(ErrorCode::InputUnreadable,
                             std::string("truncated or corrupt ") + m_info.format.substr(5) + " (" + err + ")", m_info.path);
        return {};
    }

private:
    const Plugin& m_pl;
    void* m_handle;
};

}  // namespace

std::vector<std::string> oiioPluginCandidates() {
    std::vector<std::string> out;
    if (const char* env = std::getenv("PROBE_PLUGIN_PATH"); env && *env) {
        std::string s(env);
        size_t start = 0;
        while (start <= s.size()) {
            size_t end = s.find(':', start);
            if (end == std::string::npos) end = s.size();
            std::string entry = s.substr(start, end - start);
            if (!entry.empty()) {
                const bool is_file = entry.size() > 3 && entry.compare(entry.size() - 3, 3, ".so") == 0;
                out.push_back(is_file ? entry : entry + "/" + kOiioPluginName);
            }
            start = end + 1;
        }
    }
    char exe[4096];
    const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n > 0) {
        exe[n] = '\0';
        const std::string dir = directoryOf(exe);
        out.push_back(dir + "/" + kOiioPluginName);
        out.push_back(dir + "/../lib/" + kOiioPluginName);
    }
    out.push_back(std::string(PROBE_PLUGIN_BUILD_DIR) + "/" + kOiioPluginName);
    return out;
}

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
        return makeError(ErrorCode::InputUnreadable, e.empty() ? std::string(kUnrecognised) : std::string(kUnrecognised) + " (" + e + ")", path);
    }
    const long long w = oi.width, h = oi.height;
    if (w <= 0 || h <= 0 || w * h > opt.max_pixels) {
        pl.close(handle);
        if (w <= 0 || h <= 0)
            return makeError(ErrorCode::InputInvalid, "image is " + std::to_string(w) + "x" + std::to_string(h) + " pixels", path);
        return makeError(ErrorCode::InputInvalid,
                         "image is " + std::to_string(w) + "x" + std::to_string(h) + " = " + std::to_string(w * h) +
                             " pixels, more than --max-pixels " + std::to_string(opt.max_pixels),
                         path);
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

}  // namespace probe::detail
