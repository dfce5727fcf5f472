cmake_minimum_required(VERSION 3.22)
project(stplace VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STPLACE_BUILD_TESTS "Build the GoogleTest suite" ON)
option(STPLACE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(STPLACE_FUZZ "Build the fuzz targets with libFuzzer (clang; scripts/fuzz)" OFF)
if(STPLACE_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Every dependency is a Debian package (scripts/deps installs them).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(NLopt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# The version as `git describe` says it, for the provenance of every result.
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_SOURCE_DIR}
                OUTPUT_VARIABLE STPLACE_GIT_DESCRIBE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT STPLACE_GIT_DESCRIBE)
  set(STPLACE_GIT_DESCRIBE "unknown")
endif()
configure_file(src/version.cpp.in ${CMAKE_BINARY_DIR}/generated/version.cpp @ONLY)

add_library(stplace_warnings INTERFACE)
target_compile_options(stplace_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wconversion -Wno-sign-conversion)

# The physics: time, Sun, orbit, attitude, trackers, metrics, Monte Carlo.
add_library(stplace_model STATIC
  src/time.cpp src/sun.cpp src/orbit.cpp src/attitude.cpp src/flight.cpp
  src/tracker.cpp src/tracker_simd.cpp src/metrics.cpp src/simulation.cpp src/rng.cpp src/parallel.cpp
  ${CMAKE_BINARY_DIR}/generated/version.cpp)
target_include_directories(stplace_model PUBLIC include)
target_include_directories(stplace_model PRIVATE src ${RANDOM123_INCLUDE_DIR})
target_link_libraries(stplace_model PUBLIC Threads::Threads
                      PRIVATE Eigen3::Eigen stplace_warnings)
# Without errno, sqrt is one instruction and the tracker loops vectorise; the
# value is the same correctly rounded IEEE result, and stplace never reads errno.
# No -ffast-math and no -march: results stay bit-identical on every x86-64.
target_compile_options(stplace_model PRIVATE -fno-math-errno)

# Allowed mounting regions: the only target that sees CGAL.
add_library(stplace_region STATIC src/region.cpp)
target_include_directories(stplace_region PUBLIC include)
target_link_libraries(stplace_region PRIVATE CGAL::CGAL stplace_warnings)

# Derivative-free search with NLopt: knows nothing of orbits.
add_library(stplace_optimiser STATIC src/optimiser.cpp)
target_include_directories(stplace_optimiser PUBLIC include)
target_link_libraries(stplace_optimiser PRIVATE NLopt::nlopt stplace_warnings)

# The problem file: loading, validation, defaults, the resolved form.
add_library(stplace_problem STATIC src/problem.cpp src/json_reader.cpp src/overrides.cpp src/files.cpp
                                   src/report.cpp)
target_include_directories(stplace_problem PUBLIC include PRIVATE src)
target_link_libraries(stplace_problem PUBLIC stplace_model stplace_region nlohmann_json::nlohmann_json
                      PRIVATE stplace_optimiser OpenSSL::Crypto stplace_warnings)

# A placement study: the placement problem searched by the optimiser.
add_library(stplace_plot STATIC src/plot.cpp)
target_include_directories(stplace_plot PUBLIC include)
target_link_libraries(stplace_plot PRIVATE stplace_warnings)

add_library(stplace_study STATIC src/placement.cpp src/study.cpp src/skymap.cpp src/figures.cpp
                          src/bench.cpp src/journal.cpp)
target_include_directories(stplace_study PUBLIC include)
target_link_libraries(stplace_study PUBLIC stplace_problem stplace_optimiser stplace_plot PRIVATE stplace_warnings)
target_include_directories(stplace_study PRIVATE src)

# The command line: a thin layer over the library.
add_executable(stplace src/cli/main.cpp)
target_link_libraries(stplace PRIVATE stplace_study CLI11::CLI11 stplace_warnings)
set_target_properties(stplace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

if(STPLACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STPLACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(fuzz)
