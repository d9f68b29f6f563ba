# SPDX-License-Identifier: Apache-2.0
# A project that uses an installed probe the way a user's would (docs/build.md#asset-steps):
# find_package, the asset-step functions, and a program linking probe::probe. Built against the
# install by tests/consumer/run_consumer.py, with Ninja and with Unix Makefiles.
#   cmake -S tests/consumer -B B -DCMAKE_PREFIX_PATH=PREFIX -DPROBE_SAMPLES=DIR
cmake_minimum_required(VERSION 3.25)
project(probe_consumer LANGUAGES CXX)

find_package(probe 0.2 CONFIG REQUIRED)
set(PROBE_SAMPLES "${CMAKE_CURRENT_SOURCE_DIR}/../../data_samples" CACHE PATH "sky and scene inputs")

probe_sh(OUTPUT sh/sky.json INPUT ${PROBE_SAMPLES}/sky_sun_latlong.exr)
probe_sh(OUTPUT sh/sky.threejs.json INPUT ${PROBE_SAMPLES}/sky_sun_latlong.exr FORMAT threejs)
probe_irradiance(OUTPUT irr/sky_irr.exr SH ${CMAKE_CURRENT_BINARY_DIR}/sh/sky.json OPTIONS --size 64x32)
probe_specular(OUTPUT ibl/sky.ktx2 INPUT ${PROBE_SAMPLES}/sky_sun_latlong.exr OPTIONS --size 16 --levels 2)
probe_shadow_maps(GLTF ${PROBE_SAMPLES}/scene.gltf PREFIX shadows/scene MANIFEST shadows/scene.shadows.json
                  OUTPUTS_VAR shadow_files OPTIONS --size 64)
add_custom_target(assets ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/sh/sky.json
                  ${CMAKE_CURRENT_BINARY_DIR}/sh/sky.threejs.json ${CMAKE_CURRENT_BINARY_DIR}/irr/sky_irr.exr
                  ${CMAKE_CURRENT_BINARY_DIR}/ibl/sky.ktx2 ${shadow_files})
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/shadow_files.txt "${shadow_files}")

# libprobe itself: the SH of a constant environment, through the public headers only.
add_executable(probe_consumer_lib main.cpp)
target_link_libraries(probe_consumer_lib PRIVATE probe::probe)

# A regression test of baked lighting (docs/probediff.md#a-ci-regression-test-for-baked-lighting): the SH baked by the asset step
# against the committed reference; it fails (probediff exits 5) when the sky moves the lighting
# by more than the default tolerances.
enable_testing()
add_test(NAME lighting_regression
         COMMAND probe::probediff ${CMAKE_CURRENT_BINARY_DIR}/sh/sky.json ${CMAKE_CURRENT_SOURCE_DIR}/reference/sky.json -q)
