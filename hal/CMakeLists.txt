# HAL: the meeting point of the firmware and the plant emulator (see hal/README.md).
#
#   fuelpump_protocol    portable codecs, E2E receivers, signal tables (hal/protocol):
#                        C++17, no OS, no heap, no exceptions; host and Cortex-M4F
#   fuelpump_hal         INTERFACE: CanFrame, Bus, the plant link header, plus
#                        fuelpump_protocol (the core's side of the link is the
#                        application's: firmware/app protocol_link.hpp)
#   fuelpump_cli         host only: the command-line parser of every program (CLI11)
#   fuelpump_hal_linux   host only: SocketCAN and UDP transports, make_bus, candump log
#   fuelpump-candump     host only: candump -L for any make_bus() transport
#   fuelpump_dbc         host only: DBC reader and README renderer (tests, generator)
#   fuelpump-protocol-doc, target fuelpump_protocol_readme: regenerate
#                        hal/protocol/README.md from hal/protocol/fuelpump.dbc
#
# Safe to add_subdirectory() from a cross build: only the portable part is defined then.

set(FUELPUMP_PROTOCOL_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/src/codec.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/src/e2e.cpp)
set(FUELPUMP_PROTOCOL_INCLUDE_DIRS
  ${CMAKE_CURRENT_SOURCE_DIR}/protocol/include
  ${CMAKE_CURRENT_SOURCE_DIR}/include)

add_library(fuelpump_protocol STATIC ${FUELPUMP_PROTOCOL_SOURCES})
target_include_directories(fuelpump_protocol PUBLIC ${FUELPUMP_PROTOCOL_INCLUDE_DIRS})
target_compile_features(fuelpump_protocol PUBLIC cxx_std_17)
target_link_libraries(fuelpump_protocol PRIVATE fuelpump_warnings)

add_library(fuelpump_hal INTERFACE)
target_include_directories(fuelpump_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fuelpump_hal INTERFACE fuelpump_protocol fuelpump_warnings)  # no control law here

if(CMAKE_CROSSCOMPILING)
  return()
endif()

# One argument parser for every host program (hal/cli/include/fuelpump/cli/cli.hpp):
# CLI11 from Debian, typed options with ranges, exit 2 on a bad command line.
find_package(CLI11 CONFIG REQUIRED)
add_library(fuelpump_cli INTERFACE)
target_include_directories(fuelpump_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/cli/include)
target_link_libraries(fuelpump_cli INTERFACE CLI11::CLI11)

# Real-time execution and timing measurement on Linux (hal/rt/README.md).
add_subdirectory(rt)

set(FUELPUMP_HAL_LINUX_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/linux_util.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/socketcan_bus.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/udp_bus.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/bus_factory.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/candump_log.cpp)
set(FUELPUMP_HAL_LINUX_INCLUDE_DIRS
  ${CMAKE_CURRENT_SOURCE_DIR}/linux/include
  ${CMAKE_CURRENT_SOURCE_DIR}/linux)

add_library(fuelpump_hal_linux STATIC ${FUELPUMP_HAL_LINUX_SOURCES})
target_include_directories(fuelpump_hal_linux PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/linux/include
                                              PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/linux)
target_link_libraries(fuelpump_hal_linux PUBLIC fuelpump_hal PRIVATE fuelpump_warnings)

# candump -L for any make_bus() transport (UDP included).
add_executable(fuelpump-candump linux/tools/fuelpump_candump.cpp)
target_link_libraries(fuelpump-candump PRIVATE fuelpump_hal_linux fuelpump_cli fuelpump_warnings)

# For tests that build the sources into a static binary of their own (the vcan
# self-test links -static, which the sanitizer runtimes cannot).
set(FUELPUMP_HAL_STATIC_SOURCES ${FUELPUMP_PROTOCOL_SOURCES} ${FUELPUMP_HAL_LINUX_SOURCES} CACHE INTERNAL "")
set(FUELPUMP_HAL_STATIC_INCLUDE_DIRS ${FUELPUMP_PROTOCOL_INCLUDE_DIRS} ${FUELPUMP_HAL_LINUX_INCLUDE_DIRS}
    CACHE INTERNAL "")
set(FUELPUMP_PROTOCOL_DIR ${CMAKE_CURRENT_SOURCE_DIR}/protocol CACHE INTERNAL "")

add_library(fuelpump_dbc STATIC protocol/tools/dbc.cpp protocol/tools/readme.cpp)
target_include_directories(fuelpump_dbc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/protocol/tools)
target_link_libraries(fuelpump_dbc PRIVATE fuelpump_warnings)

add_executable(fuelpump-protocol-doc protocol/tools/protocol_doc_main.cpp)
target_link_libraries(fuelpump-protocol-doc PRIVATE fuelpump_dbc fuelpump_warnings)

# Not part of "all": rewrites the page in the source tree on request.
add_custom_target(fuelpump_protocol_readme
  COMMAND fuelpump-protocol-doc ${CMAKE_CURRENT_SOURCE_DIR}/protocol/fuelpump.dbc
          ${CMAKE_CURRENT_SOURCE_DIR}/protocol/README.md.in ${CMAKE_CURRENT_SOURCE_DIR}/protocol/README.md
  DEPENDS fuelpump-protocol-doc
  COMMENT "Regenerating hal/protocol/README.md from hal/protocol/fuelpump.dbc"
  VERBATIM)
