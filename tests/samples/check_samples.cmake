# SPDX-License-Identifier: Apache-2.0
# Regenerates data_samples/ into a scratch directory and requires every file to be byte-identical
# to the committed one (so nobody edits the samples by hand), and every committed sample to be
# produced by the generator.
#   cmake -DGENERATOR=<probe_make_samples> -DSAMPLES=<data_samples> -DSCRATCH=<dir> -P check_samples.cmake
foreach(var GENERATOR SAMPLES SCRATCH)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_samples.cmake: -D${var}=... is required")
  endif()
endforeach()

file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}")
execute_process(COMMAND "${GENERATOR}" -q "${SCRATCH}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "probe_make_samples failed with exit code ${rc}")
endif()

file(GLOB produced RELATIVE "${SCRATCH}" "${SCRATCH}/*")
file(GLOB committed RELATIVE "${SAMPLES}" "${SAMPLES}/*")
list(REMOVE_ITEM committed README.md)
set(failures "")
foreach(f IN LISTS produced)
  if(NOT EXISTS "${SAMPLES}/${f}")
    list(APPEND failures "${f}: generated but not committed")
    continue()
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${SCRATCH}/${f}" "${SAMPLES}/${f}"
                  RESULT_VARIABLE diff)
  if(NOT diff EQUAL 0)
    list(APPEND failures "${f}: differs from the regenerated file (run probe_make_samples data_samples)")
  endif()
endforeach()
foreach(f IN LISTS committed)
  if(NOT EXISTS "${SCRATCH}/${f}")
    list(APPEND failures "${f}: committed but not produced by probe_make_samples")
  endif()
endforeach()
if(failures)
  list(JOIN failures "\n  " text)
  message(FATAL_ERROR "data_samples/ is not reproducible:\n  ${text}")
endif()
list(LENGTH produced n)
message(STATUS "data_samples/: ${n} files reproduced byte-for-byte")
