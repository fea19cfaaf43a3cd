# Real-time execution and timing measurement on Linux (namespace fuelpump::rt):
# thread setup, the periodic driver and its histograms, the SPSC log ring, the
# shared loop options and reports. The HIL firmware process links fuelpump_rt.
# Linux host only (POSIX clocks, SCHED_FIFO, mlockall, /proc).
if(CMAKE_CROSSCOMPILING OR NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
  return()
endif()
find_package(Threads REQUIRED)

add_library(fuelpump_rt STATIC
  src/options.cpp
  src/report.cpp
  src/rt_thread.cpp
  src/system_info.cpp)
target_include_directories(fuelpump_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fuelpump_rt PUBLIC Threads::Threads fuelpump_cli PRIVATE fuelpump_warnings)
target_compile_features(fuelpump_rt PUBLIC cxx_std_17)

# The control core's workload without plant or bus: a synthetic steady sensor
# stream at 56 L/min (also used by tools/bench).
add_library(fuelpump_synthetic_stream STATIC rtloop/synthetic_stream.cpp)
target_include_directories(fuelpump_synthetic_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/rtloop/include)
target_link_libraries(fuelpump_synthetic_stream PUBLIC fuelpump_core PRIVATE fuelpump_warnings)

# The firmware's fast loop alone under the real-time driver.
add_executable(fuelpump-rtloop rtloop/rtloop_main.cpp)
target_link_libraries(fuelpump-rtloop PRIVATE fuelpump_rt fuelpump_synthetic_stream fuelpump_warnings)
