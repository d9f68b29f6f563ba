// SPDX-License-Identifier: Apache-2.0
// Private: the seam between libprobe (exr_io.cpp) and the OpenEXR plugin `probe_exr`
// (exr_plugin.cpp, the only libprobe file that includes OpenEXR).
//
// probe_exr.so is a MODULE linking OpenEXR (+ Iex, Imath, IlmThread); libprobe dlopen()s it
// (plugin_loader.h) the first time an EXR is read or written, so that a process that reads a
// .hdr/.pfm and writes only JSON never maps libOpenEXR (≈4.5 ms of loader time per process).
//
// Like probe_ocio's, the seam is C++ (same build, same toolchain: std::string, probe::Result,
// ExrImage, ReadOptions and ImageReader objects cross it), guarded by the ABI version
// (`probe_exr_abi_version()` == PROBE_EXR_ABI_VERSION) and ExrApi::build_id == kPluginBuildId.
// The plugin is never unloaded: readers it made (whose vtables live in it) stay valid.
#pragma once

#include <memory>
#include <string>

#include <probe/error.h>
#include <probe/image_io.h>

#include "core/plugin_loader.h"

/// Bumped whenever ExrApi, ExrImage, ReadOptions, ImageInfo or ImageReader change.
#define PROBE_EXR_ABI_VERSION 3

namespace probe::detail {

/// The plugin's file name.
constexpr const char* kExrPluginName = "probe_exr.so";

/// The plugin's functions; every OpenEXR/Iex exception is caught inside and returned as an error.
struct ExrApi {
    int abi_version;       ///< PROBE_EXR_ABI_VERSION of the plugin
    const char* build_id;  ///< kPluginBuildId of the plugin
    /// writeExr() of image_io.h for an ExrImage already validated by exr_io.cpp. Errors: OutputFailed.
    Status (*write_exr)(const std::string& path, const ExrImage& image);
    /// openExrReader() of exr_io.h (same errors).
    Result<std::unique_ptr<ImageReader>> (*open_exr_reader)(const std::string& path, const ReadOptions& opt);
};

/// The plugin's entry points (extern "C", default visibility).
extern "C" {
typedef int (*ProbeExrAbiVersionFn)(void);
typedef const ExrApi* (*ProbeExrApiFn)(void);
}

/// Loads the plugin if needed; nullptr when it cannot be loaded (then exrPluginFailure() says why).
const ExrApi* exrApi();

/// What was searched and why nothing loaded ("" once loaded).
std::string exrPluginFailure();

/// True once the plugin has been loaded into this process.
bool exrPluginLoaded();

}  // namespace probe::detail
