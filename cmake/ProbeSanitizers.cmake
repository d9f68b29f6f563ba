# SPDX-License-Identifier: Apache-2.0
# probe_add_sanitizers(target): adds -fsanitize=${PROBE_SANITIZE} to one target.
function(probe_add_sanitizers target)
  if(PROBE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=${PROBE_SANITIZE} -fno-omit-frame-pointer
                                             -fno-sanitize-recover=all)
    target_link_options(${target} PRIVATE -fsanitize=${PROBE_SANITIZE})
  endif()
endfunction()
