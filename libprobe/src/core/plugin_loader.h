// SPDX-License-Identifier: Apache-2.0
// Private: finding and dlopen()ing libprobe's on-demand plugins (probe_oiio.so, probe_ocio.so).
// Each plugin links one heavy library (OpenImageIO, OpenColorIO) that a process then maps only
// when it needs it; the plugin-specific loaders (oiio_loader.cpp, color.cpp) check symbols and
// ABI versions through the callback of loadPlugin().
#pragma once

#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include <dlfcn.h>

#define PROBE_PLUGIN_STR2(x) #x
#define PROBE_PLUGIN_STR(x) PROBE_PLUGIN_STR2(x)

namespace probe::detail {

/// What a plugin with a C++ seam (probe_ocio) must share with libprobe beyond its ABI version:
/// the C++ toolchain (compiler version, libstdc++ release date, dual-ABI choice).
constexpr const char* kPluginBuildId =
    "compiler " __VERSION__
    " libstdc++ " PROBE_PLUGIN_STR(__GLIBCXX__) " cxx11abi " PROBE_PLUGIN_STR(_GLIBCXX_USE_CXX11_ABI);

/// Where a plugin file named `file_name` ("probe_oiio.so") is looked for, in order: each entry
/// of $PROBE_PLUGIN_PATH (':'-separated; an entry ending in ".so" is a file, tried for every
/// plugin, otherwise a directory), the directory of /proc/self/exe, ../lib beside it, the plugin
/// folder of the install layout relative to it (PROBE_PLUGIN_RELATIVE_DIR, e.g. ../lib/probe), and,
/// in executables that link the probe_build_tree object, the build tree's lib/.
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

/// A loaded plugin with a C++ seam (probe_ocio, probe_exr): its table of entry points, or why
/// there is none.
template <class Api>
struct CppPlugin {
    const Api* api = nullptr;  ///< nullptr when not loadable
    std::string failure;       ///< why (when api == nullptr)
};

/// Loads a plugin with a C++ seam on the first get() (thread-safe) and keeps it (never
/// unloaded: objects made inside it point into it). The plugin exports `int abi_symbol(void)`
/// and `const Api* entry_symbol(void)`; `Api` has `int abi_version` and `const char* build_id`,
/// both checked against libprobe's (ABI version, kPluginBuildId).
template <class Api>
class CppPluginLoader {
public:
    constexpr CppPluginLoader(const char* file, const char* abi_symbol, const char* entry_symbol, int abi_version,
                              const char* name)
        : m_file(file),
          m_abi_symbol(abi_symbol),
          m_entry_symbol(entry_symbol),
          m_abi_version(abi_version),
          m_name(name) {}

    const CppPlugin<Api>& get() {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_plugin) return *m_plugin;
        auto* pl = new CppPlugin<Api>;
        const PluginLoad load = loadPlugin(m_file, [&](void* lib) -> std::string {
            if (std::string why = checkPluginAbi(lib, m_abi_symbol, m_abi_version, m_name); !why.empty()) return why;
            using Entry = const Api* (*)();
            auto entry = reinterpret_cast<Entry>(::dlsym(lib, m_entry_symbol));
            const Api* api = entry ? entry() : nullptr;
            if (!api || api->abi_version != m_abi_version) return std::string("not a ") + m_name + " plugin";
            if (std::string why = checkPluginBuildId(api->build_id); !why.empty()) return why;
            pl->api = api;
            return {};
        });
        if (!load.lib) {
            pl->api = nullptr;
            pl->failure = load.failure;
        }
        m_plugin = pl;
        return *pl;
    }
    /// True once get() has loaded the plugin (never loads it).
    bool loaded() {
        std::lock_guard<std::mutex> lock(m_mutex);
        return m_plugin && m_plugin->api;
    }

private:
    const char *m_file, *m_abi_symbol, *m_entry_symbol;
    int m_abi_version;
    const char* m_name;
    std::mutex m_mutex;
    CppPlugin<Api>* m_plugin = nullptr;
};

}  // namespace probe::detail
