find_package(benchmark REQUIRED)

add_executable(bench_simulation bench_simulation.cpp)
target_link_libraries(bench_simulation PRIVATE stplace_model benchmark::benchmark stplace_warnings)

if(STPLACE_BUILD_TESTS)
  # Smoke mode: keeps the benchmarks compiling and running; numbers come from scripts/bench.
  add_test(NAME benchmarks.smoke
           COMMAND bench_simulation --benchmark_min_time=0.01 --benchmark_filter=/8640)
endif()
