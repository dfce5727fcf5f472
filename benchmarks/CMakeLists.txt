find_package(benchmark REQUIRED)

add_executable(bench_simulation bench_simulation.cpp)
target_link_libraries(bench_simulation PRIVATE stplace_simulation benchmark::benchmark stplace_warnings)

if(STPLACE_BUILD_TESTS)
  # Smoke mode: keeps the benchmarks compiling and running; numbers come from scripts/bench.
  add_test(NAME benchmarks.smoke
           COMMAND bench_simulation --benchmark_min_time=0.01 --benchmark_filter=/8640|/17280)
endif()

add_executable(bench_study bench_study.cpp)
target_link_libraries(bench_study PRIVATE stplace_output benchmark::benchmark stplace_warnings)
target_compile_definitions(bench_study PRIVATE STPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(STPLACE_BUILD_TESTS)
  add_test(NAME benchmarks.study_smoke
           COMMAND bench_study --benchmark_min_time=0.01 --benchmark_filter=Evaluation/1)
endif()

add_executable(bench_limits bench_limits.cpp)
target_link_libraries(bench_limits PRIVATE stplace_simulation benchmark::benchmark stplace_warnings)
if(STPLACE_BUILD_TESTS)
  add_test(NAME benchmarks.limits_smoke
           COMMAND bench_limits --benchmark_min_time=0.01 --benchmark_filter=Peak|Map.*/256)
endif()

add_executable(bench_structure bench_structure.cpp)
target_link_libraries(bench_structure PRIVATE stplace_structure stplace_model benchmark::benchmark
                      stplace_warnings)
if(STPLACE_BUILD_TESTS)
  add_test(NAME benchmarks.structure_smoke
           COMMAND bench_structure --benchmark_min_time=0.01 --benchmark_filter=Grid/32)
endif()
