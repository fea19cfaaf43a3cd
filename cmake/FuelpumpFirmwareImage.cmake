# fuelpump_firmware_image(<target> LINKER_SCRIPT <file> FLASH_BYTES <n> RAM_BYTES <n>
#                         [NO_BINARIES])
# Links <target> (an executable of a cross build) with the linker script and a map file,
# then, after every link: <name>.bin and <name>.hex next to the .elf (unless
# NO_BINARIES) and a size report against the given flash and RAM budgets
# (cmake/FuelpumpSizeReport.cmake).
include_guard(GLOBAL)

function(fuelpump_firmware_image target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "NO_BINARIES" "LINKER_SCRIPT;FLASH_BYTES;RAM_BYTES" "")
  foreach(required LINKER_SCRIPT FLASH_BYTES RAM_BYTES)
    if(NOT arg_${required})
      message(FATAL_ERROR "fuelpump_firmware_image(${target}): ${required} is required")
    endif()
  endforeach()
  if(NOT CMAKE_OBJCOPY OR NOT CMAKE_SIZE)
    message(FATAL_ERROR "fuelpump_firmware_image: objcopy/size not found (use cmake/arm-none-eabi.cmake)")
  endif()

  set(elf $<TARGET_FILE:${target}>)
  set(stem $<TARGET_FILE_DIR:${target}>/$<TARGET_FILE_BASE_NAME:${target}>)
  target_link_options(${target} PRIVATE -T${arg_LINKER_SCRIPT} -Wl,-Map=${stem}.map)
  set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS ${arg_LINKER_SCRIPT})

  set(binaries)
  if(NOT arg_NO_BINARIES)
    set(binaries
      COMMAND ${CMAKE_OBJCOPY} -O binary ${elf} ${stem}.bin
      COMMAND ${CMAKE_OBJCOPY} -O ihex ${elf} ${stem}.hex)
  endif()
  add_custom_command(TARGET ${target} POST_BUILD
    ${binaries}
    COMMAND ${CMAKE_COMMAND} -DELF=${elf} -DSIZE_TOOL=${CMAKE_SIZE}
            -DFLASH_BYTES=${arg_FLASH_BYTES} -DRAM_BYTES=${arg_RAM_BYTES}
            -P ${CMAKE_CURRENT_FUNCTION_LIST_DIR}/FuelpumpSizeReport.cmake
    VERBATIM)
endfunction()
