# ctest script: compile test_fixed_m3_probe.cpp for a Cortex-M3 with
# soft-float and check its symbols. Fails on any float or double soft-float
# helper (__aeabi_f*, __aeabi_d*, conversions *2f / *2d) and on any 64-bit
# helper __aeabi_l* except __aeabi_ldivmod; lists the helpers it does call.
# -D ARM_GXX, ARM_NM, INCLUDE_DIR, SOURCE, OBJECT
foreach(var ARM_GXX ARM_NM INCLUDE_DIR SOURCE OBJECT)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "test_fixed_m3_probe.cmake: -D${var}= missing")
  endif()
endforeach()
execute_process(
  COMMAND ${ARM_GXX} -mcpu=cortex-m3 -mthumb -mfloat-abi=soft -O2 -std=c++17 -Wall -Wextra -Wconversion
          -Wsign-conversion -Werror -I${INCLUDE_DIR} -c ${SOURCE} -o ${OBJECT}
  RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "Cortex-M3 build of the fixed-point probe failed:\n${err}")
endif()
execute_process(COMMAND ${ARM_NM} ${OBJECT} RESULT_VARIABLE rc OUTPUT_VARIABLE symbols)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${ARM_NM} failed")
endif()
string(REGEX MATCHALL "fixed_probe_[a-z_]+" probes "${symbols}")
list(LENGTH probes n_probes)
if(n_probes LESS 18)
  message(FATAL_ERROR "expected the 18 probe functions in the object, found ${n_probes}:\n${symbols}")
endif()
string(REGEX MATCHALL "U [_a-zA-Z0-9]+" undefined "${symbols}")
set(bad "")
foreach(u IN LISTS undefined)
  string(SUBSTRING "${u}" 2 -1 name)
  if(name MATCHES "^__aeabi_[fd]" OR name MATCHES "^__aeabi_[a-z0-9]*2[fd]" OR
     (name MATCHES "^__aeabi_l" AND NOT name STREQUAL "__aeabi_ldivmod") OR
     name MATCHES "^(sqrt|sin|cos|atan|exp|log|pow|floor|round)")
    list(APPEND bad ${name})
  endif()
endforeach()
message(STATUS "Cortex-M3 soft-float probe: ${n_probes} integer ops; library calls: ${undefined}")
if(bad)
  message(FATAL_ERROR "float / libm / 64-bit helpers in the integer ops: ${bad}")
endif()
