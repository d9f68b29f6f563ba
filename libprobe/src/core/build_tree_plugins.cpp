// SPDX-License-Identifier: Apache-2.0
// The build tree's plugin folder for executables that are never installed (plugin_loader.cpp).
extern "C" const char* probe_build_tree_plugin_dir() { return PROBE_PLUGIN_BUILD_DIR; }
