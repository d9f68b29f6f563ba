// SPDX-License-Identifier: Apache-2.0
// Plugin search and dlopen() shared by every on-demand plugin (plugin_loader.h).
#include "core/plugin_loader.h"

#include <cstdlib>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <unistd.h>

// Defined only in executables that link the probe_build_tree object (tests, benchmarks): the build
// tree's plugin folder. Installed tools never carry that path (docs/build.md#plugins).
extern "C" const char* probe_build_tree_plugin_dir() __attribute__((weak));

namespace probe::detail {

namespace {

std::string directoryOf(const std::string& p) {
    const size_t slash = p.rfind('/');
    return slash == std::string::npos ? std::string(".") : p.substr(0, slash);
}

}  // namespace

std::vector<std::string> pluginCandidates(const std::string& file_name) {
    std::vector<std::string> out;
    if (const char* env = std::getenv("PROBE_PLUGIN_PATH"); env && *env) {
        const std::string s(env);
        size_t start = 0;
        while (start <= s.size()) {
            size_t end = s.find(':', start);
            if (end == std::string::npos) end = s.size();
            std::string entry = s.substr(start, end - start);
            if (!entry.empty()) {
                const bool is_file = entry.size() > 3 && entry.compare(entry.size() - 3, 3, ".so") == 0;
                out.push_back(is_file ? entry : entry + "/" + file_name);
            }
            start = end + 1;
        }
    }
    char exe[4096];
    const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof(exe) - 1);
    if (n > 0) {
        exe[n] = '\0';
        const std::string dir = directoryOf(exe);
        out.push_back(dir + "/" + file_name);
        out.push_back(dir + "/../lib/" + file_name);
        out.push_back(dir + "/" PROBE_PLUGIN_RELATIVE_DIR "/" + file_name);
    }
    if (probe_build_tree_plugin_dir) out.push_back(std::string(probe_build_tree_plugin_dir()) + "/" + file_name);
    return out;
}

PluginLoad loadPlugin(const std::string& file_name, const PluginCheck& check) {
    PluginLoad out;
    std::string searched;
    std::string why;
    for (const std::string& file : pluginCandidates(file_name)) {
        searched += (searched.empty() ? "" : ", ") + file;
        if (::access(file.c_str(), F_OK) != 0) continue;
        void* lib = ::dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!lib) {
            const char* e = ::dlerror();
            why += "; " + file + ": " + (e ? e : "dlopen failed");
            continue;
        }
        const std::string refused = check(lib);
        if (refused.empty()) {
            out.lib = lib;
            return out;
        }
        why += "; " + file + ": " + refused;
        ::dlclose(lib);
    }
    out.failure = "searched " + searched + why;
    return out;
}

std::string checkPluginAbi(void* lib, const char* symbol, int expected, const std::string& plugin) {
    using AbiVersionFn = int (*)();
    auto version = reinterpret_cast<AbiVersionFn>(::dlsym(lib, symbol));
    if (!version) return "not a " + plugin + " plugin";
    const int v = version();
    if (v != expected) return "plugin ABI version " + std::to_string(v) + ", expected " + std::to_string(expected);
    return {};
}

std::string checkPluginBuildId(const char* build_id) {
    if (build_id && std::string(build_id) == kPluginBuildId) return {};
    return std::string("built with another toolchain (") + (build_id ? build_id : "?") + ", expected " +
           kPluginBuildId + ")";
}

}  // namespace probe::detail
