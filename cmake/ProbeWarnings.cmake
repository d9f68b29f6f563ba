# SPDX-License-Identifier: Apache-2.0
# probe_warnings: an INTERFACE target every project target links.
add_library(probe_warnings INTERFACE)
if(MSVC)
  target_compile_options(probe_warnings INTERFACE /W4)
  if(PROBE_WERROR)
    target_compile_options(probe_warnings INTERFACE /WX)
  endif()
else()
  target_compile_options(probe_warnings INTERFACE -Wall -Wextra -Wshadow)
  # __FILE__ (PROBE_ASSERT) names sources relative to the tree, so no installed binary carries
  # the absolute source or build path (docs/build.md#install).
  target_compile_options(probe_warnings INTERFACE -ffile-prefix-map=${PROJECT_SOURCE_DIR}/=
                                                  -ffile-prefix-map=${PROJECT_BINARY_DIR}/=)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
    # GCC 12 reports false -Wrestrict positives inside std::string concatenation (GCC PR 105651).
    target_compile_options(probe_warnings INTERFACE -Wno-restrict)
  endif()
  if(PROBE_WERROR)
    target_compile_options(probe_warnings INTERFACE -Werror)
  endif()
endif()
