# cmake -DELF=<file> -DSIZE_TOOL=<arm-none-eabi-size> -DFLASH_BYTES=<n> -DRAM_BYTES=<n>
#       -P FuelpumpSizeReport.cmake
# Prints what an image takes of the flash and RAM budgets. Berkeley format of size(1):
#   text = code + read-only data (+ vector table, init arrays, copy tables)
#   data = initialised RAM; its image is also stored in flash
#   bss  = zeroed RAM, including the sections reserved for the stack
# so flash = text + data and RAM = data + bss. The linker script has already failed the
# link if a region overflows; this report is for the trend.
foreach(required ELF SIZE_TOOL FLASH_BYTES RAM_BYTES)
  if(NOT DEFINED ${required})
    message(FATAL_ERROR "FuelpumpSizeReport.cmake: -D${required}=... is required")
  endif()
endforeach()

execute_process(COMMAND ${SIZE_TOOL} -B -d ${ELF}
  OUTPUT_VARIABLE size_out RESULT_VARIABLE size_rc)
if(NOT size_rc EQUAL 0)
  message(FATAL_ERROR "${SIZE_TOOL} failed on ${ELF}")
endif()
string(REGEX MATCH "\n[ \t]*([0-9]+)[ \t]+([0-9]+)[ \t]+([0-9]+)" row "${size_out}")
set(text ${CMAKE_MATCH_1})
set(data ${CMAKE_MATCH_2})
set(bss ${CMAKE_MATCH_3})
if(NOT row)
  message(FATAL_ERROR "cannot parse the output of ${SIZE_TOOL}:\n${size_out}")
endif()

math(EXPR flash_used "${text} + ${data}")
math(EXPR ram_used "${data} + ${bss}")
# Percent with one decimal, integer arithmetic only.
math(EXPR flash_permille "(${flash_used} * 1000 + ${FLASH_BYTES} / 2) / ${FLASH_BYTES}")
math(EXPR ram_permille "(${ram_used} * 1000 + ${RAM_BYTES} / 2) / ${RAM_BYTES}")
math(EXPR flash_pct "${flash_permille} / 10")
math(EXPR flash_pct_dec "${flash_permille} % 10")
math(EXPR ram_pct "${ram_permille} / 10")
math(EXPR ram_pct_dec "${ram_permille} % 10")
math(EXPR flash_kib "${FLASH_BYTES} / 1024")
math(EXPR ram_kib "${RAM_BYTES} / 1024")

get_filename_component(name ${ELF} NAME)
message("size ${name}: text ${text}  data ${data}  bss ${bss}\n"
        "  flash ${flash_used} of ${FLASH_BYTES} bytes (${flash_kib} KiB): ${flash_pct}.${flash_pct_dec} %  [text + data]\n"
        "  RAM   ${ram_used} of ${RAM_BYTES} bytes (${ram_kib} KiB): ${ram_pct}.${ram_pct_dec} %  [data + bss, stack reserve included]")
