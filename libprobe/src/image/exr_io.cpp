// SPDX-License-Identifier: Apache-2.0
// The EXR side of image_io in libprobe: argument checks, and the loader of the OpenEXR plugin
// `probe_exr` (exr_plugin.cpp), dlopen()ed the first time an EXR is read or written. libprobe
// itself never links OpenEXR (docs/image_io.md, docs/build.md).
#include "image/exr_io.h"

#include <string>

#include "image/exr_plugin.h"
#include "core/plugin_loader.h"

namespace probe {

namespace detail {

namespace {

using ExrPlugin = CppPlugin<ExrApi>;

CppPluginLoader<ExrApi> g_exr(kExrPluginName, "probe_exr_abi_version", "probe_exr_api", PROBE_EXR_ABI_VERSION,
                              "probe_exr");

const ExrPlugin& exrPlugin() { return g_exr.get(); }

Error notBuilt(const char* what, const std::string& path) {
    return makeError(ErrorCode::NotBuilt,
                     std::string(what) + " needs the probe_exr plugin (OpenEXR), which was not found (" +
                         exrPlugin().failure + "; set PROBE_PLUGIN_PATH)",
                     path);
}

Status validateExrImage(const ExrImage& image) {
    if (image.width <= 0 || image.height <= 0)
        return makeError(ErrorCode::InvalidArgument, "cannot write an EXR of " + std::to_string(image.width) + "x" +
                                                         std::to_string(image.height) + " pixels");
    if (image.channel_names.empty() || image.channel_names.size() != image.data.size())
        return makeError(ErrorCode::InvalidArgument, "EXR image has " + std::to_string(image.channel_names.size()) +
                                                         " channel names but " + std::to_string(image.data.size()) +
                                                         " planes");
    const size_t n = size_t(image.width) * size_t(image.height);
    for (size_t c = 0; c < image.data.size(); ++c) {
        if (image.data[c].size() != n)
            return makeError(ErrorCode::InvalidArgument, "EXR channel '" + image.channel_names[c] + "' has " +
                                                             std::to_string(image.data[c].size()) +
                                                             " values, expected " + std::to_string(n));
        if (image.channel_names[c].empty())
            return makeError(ErrorCode::InvalidArgument, "EXR channel with an empty name");
    }
    if (image.envmap != -1 && image.envmap != 0 && image.envmap != 1)
        return makeError(ErrorCode::InvalidArgument, "EXR envmap must be -1, 0 (latlong) or 1 (cube)");
    return {};
}

}  // namespace

const ExrApi* exrApi() { return exrPlugin().api; }

std::string exrPluginFailure() { return exrPlugin().failure; }

bool exrPluginLoaded() { return g_exr.loaded(); }

Result<std::unique_ptr<ImageReader>> openExrReader(const std::string& path, const ReadOptions& opt) {
    const ExrPlugin& pl = exrPlugin();
    if (!pl.api) return notBuilt("reading EXR", path);
    return pl.api->open_exr_reader(path, opt);
}

}  // namespace detail

Status writeExr(const std::string& path, const ExrImage& image) {
    if (Status v = detail::validateExrImage(image); !v) {
        Error e = v.error();
        e.path = path;
        return e;
    }
    const detail::ExrPlugin& pl = detail::exrPlugin();
    if (!pl.api) return detail::notBuilt("writing EXR", path);
    return pl.api->write_exr(path, image);
}

}  // namespace probe
