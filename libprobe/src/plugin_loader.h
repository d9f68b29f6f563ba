// SPDX-License-Identifier: Apache-2.0
// Private: finding and dlopen()ing libprobe's on-demand plugins (probe_oiio.so, probe_ocio.so).
// Each plugin links one heavy library (OpenImageIO, OpenColorIO) that a process then maps only
// when it needs it; the plugin-specific loaders (oiio_loader.cpp, color.cpp) check symbols and
// ABI versions through the callback of loadPlugin().
#pragma once

#include <functional>
#include <string>
#include <vector>

#define PROBE_PLUGIN_STR2(x) #x
#define PROBE_PLUGIN_STR(x) PROBE_PLUGIN_STR2(x)

namespace probe::detail {

/// What a plugin with a C++ seam (probe_ocio) must share with libprobe beyond its ABI version:
/// the C++ toolchain (compiler version, libstdc++ release date, dual-ABI choice).
constexpr const char* kPluginBuildId = "compiler " __VERSION__ " libstdc++ " PROBE_PLUGIN_STR(
    __GLIBCXX__) " cxx11abi " PROBE_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI);

/// Where a plugin file named `file_name` ("probe_oiio.so") is looked for, in order: each entry
/// of $PROBE_PLUGIN_PATH (':'-separated; an entry ending in ".so" is a file, tried for every
/// plugin, otherwise a directory), the directory of /proc/self/exe, ../lib beside it, and the
/// build tree's lib/ (compile definition PROBE_PLUGIN_BUILD_DIR).
std::vector<std::string> pluginCandidates(const std::string& file_name);

/// Checks a freshly dlopen()ed candidate: returns "" when it is the wanted plugin (and keeps what
/// it needs from `lib`, e.g. dlsym() results), else a short reason ("not a probe_oiio plugin").
using PluginCheck = std::function<std::string(void* lib)>;

/// The outcome of loadPlugin(): `lib` is the handle (never dlclose()d), or nullptr and `failure`
/// says what was searched and why each existing candidate was refused.
struct PluginLoad {
    void* lib = nullptr;
    std::string failure;
};

/// dlopen()s (RTLD_NOW | RTLD_LOCAL) the first candidate of pluginCandidates(file_name) that
/// exists and passes `check`; refused candidates are dlclose()d. Not thread-safe by itself: the
/// callers load once under their own mutex.
PluginLoad loadPlugin(const std::string& file_name, const PluginCheck& check);

/// For PluginCheck implementations: "" when `lib` exports `int symbol(void)` returning
/// `expected`, else the reason (missing symbol: "not a <plugin> plugin"; other version).
std::string checkPluginAbi(void* lib, const char* symbol, int expected, const std::string& plugin);

/// For plugins with a C++ seam: "" when `build_id` equals kPluginBuildId, else the reason.
std::string checkPluginBuildId(const char* build_id);

}  // namespace probe::detail
