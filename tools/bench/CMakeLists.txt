# fuelpump-bench: Google Benchmark microbenchmarks of the control core's steps.
find_package(benchmark REQUIRED)
add_executable(fuelpump-bench bench_core.cpp)
target_link_libraries(fuelpump-bench PRIVATE fuelpump_core fuelpump_synthetic_stream fuelpump_warnings
  benchmark::benchmark)
