# The control core's fast loop under hal/rt's real-time driver, without plant or
# bus (it lives with the tools: it runs the control law, which hal knows nothing of).
#   fuelpump_synthetic_stream  a synthetic steady sensor stream at 56 L/min (also tools/bench)
#   fuelpump-rtloop            the fast loop alone, for tools/jitter
add_library(fuelpump_synthetic_stream STATIC synthetic_stream.cpp)
target_include_directories(fuelpump_synthetic_stream PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(fuelpump_synthetic_stream PUBLIC fuelpump_core PRIVATE fuelpump_warnings)

add_executable(fuelpump-rtloop rtloop_main.cpp)
target_link_libraries(fuelpump-rtloop PRIVATE fuelpump_rt fuelpump_synthetic_stream fuelpump_warnings)
