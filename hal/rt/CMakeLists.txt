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

