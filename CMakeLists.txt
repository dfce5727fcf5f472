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
option(STPLACE_BUILD_PYTHON "Build the Python module (pybind11) in build/python/ and its pytest suite" ON)
option(STPLACE_PRECOMPILED_HEADERS "Precompile the heavy third-party headers of the tests (GoogleTest, nlohmann-json)" ON)
option(STPLACE_UNITY "Compile the JSON-heavy layers (problem, search, output) as unity builds" ON)
# The test programs' and fuzz replays' own code (fixtures, expectations) is compiled at
# this level whatever the build type: -O1 compiles in 60 % of -O3's time, and what the
# tests test, the libraries, keeps the build's level. The sanitizer build gives -O0 (half
# of -O1's time there). No result depends on it: no fused multiply-add, no fast-math.
set(STPLACE_TEST_OPTIMIZATION -O1 CACHE STRING "Optimisation flag of the tests' own code")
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
# ERFA (the IAU SOFA routines' free twin): the Moon and the precession matrix.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ERFA REQUIRED IMPORTED_TARGET erfa)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)

# The Python module: for Debian's interpreter, the one python3-numpy installs into (the
# first python3 on PATH may be another, without NumPy). Its libraries must be PIC.
if(STPLACE_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  set(PYBIND11_FINDPYTHON ON)
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG)
  endif()
  if(NOT Python_FOUND OR NOT pybind11_FOUND)
    message(WARNING "stplace: no Python development files or pybind11 (scripts/deps installs "
                    "python3-dev pybind11-dev): the Python module is not built")
    set(STPLACE_BUILD_PYTHON OFF)
  else()
    set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  endif()
endif()

# Open MPI for sweeps over ranks (`mpirun -n N stplace sweep ...`): on when found.
option(STPLACE_WITH_MPI "Build the sweep's MPI runner when MPI is found" ON)
set(STPLACE_MPI OFF)
if(STPLACE_WITH_MPI)
  find_package(MPI COMPONENTS CXX)
  if(MPI_CXX_FOUND)
    set(STPLACE_MPI ON)
  else()
    message(STATUS "stplace: no MPI (scripts/deps installs libopenmpi-dev): sweeps run on one process")
  endif()
endif()

option(STPLACE_SIMD "Build the SSE2, AVX2 and AVX-512 tracker kernels (x86-64 only; OFF: the portable scalar path alone)" ON)
if(STPLACE_SIMD AND NOT CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|i[3-6]86")
  message(STATUS "stplace: ${CMAKE_SYSTEM_PROCESSOR} is not x86: the scalar kernels only")
  set(STPLACE_SIMD OFF CACHE BOOL "" FORCE)
endif()

# No compiler may fuse a multiply and an add anywhere: every kernel path (and the
# reference) must make the same decision at every step, bit for bit.
add_compile_options(-ffp-contract=off)

add_library(stplace_warnings INTERFACE)
target_compile_options(stplace_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wconversion -Wno-sign-conversion -Wno-missing-field-initializers)
# Clang (the sanitizer build's compiler, scripts/fuzz's): the vector passes combine
# conditions with & on purpose (no branch, so the loop if-converts), and GCC's ivdep pragma
# is GCC's alone.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  target_compile_options(stplace_warnings INTERFACE -Wno-bitwise-instead-of-logical
                         -Wno-unknown-pragmas)
endif()

# One folder a layer, each its own library; a layer links only those below it
# (docs/architecture.md; tests/architecture checks the includes):
#   core <- model <- simulation <- problem <- search <- output <- cli
#   optimiser (NLopt) and region (CGAL) depend on core alone.
add_subdirectory(src/core)
add_subdirectory(src/model)
add_subdirectory(src/simulation)
add_subdirectory(src/optimizer)
add_subdirectory(src/problem)
add_subdirectory(src/search)
add_subdirectory(src/output)
add_subdirectory(src/app)
add_subdirectory(src/cli)

if(STPLACE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STPLACE_BUILD_PYTHON)
  add_subdirectory(src/python)  # after enable_testing(): it adds the pytest suite
endif()
if(STPLACE_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
add_subdirectory(fuzz)
