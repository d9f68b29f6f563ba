# SPDX-License-Identifier: Apache-2.0
# cmake -DCMD=prog|arg... [-DIN=file] -DOUT=file -P ProbeRunToFile.cmake: runs CMD with stdin from
# IN (if given) and stdout to OUT, failing the build when CMD fails (man pages, completions).
string(REPLACE "|" ";" cmd "${CMD}")
if(IN)
  execute_process(COMMAND ${cmd} INPUT_FILE ${IN} OUTPUT_FILE ${OUT}.tmp RESULT_VARIABLE rc)
else()
  execute_process(COMMAND ${cmd} OUTPUT_FILE ${OUT}.tmp RESULT_VARIABLE rc)
endif()
if(NOT rc EQUAL 0)
  file(REMOVE ${OUT}.tmp)
  message(FATAL_ERROR "${CMD} failed: ${rc}")
endif()
file(RENAME ${OUT}.tmp ${OUT})
