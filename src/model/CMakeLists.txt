# The physics of one flight: time, Sun, orbit, attitude, the history, the trackers'
# tests and their kernels (kernels/: one template, one file per instruction set).
set(kernel_sources kernels/dispatch.cpp kernels/kernels_scalar.cpp)
if(STPLACE_SIMD)
  list(APPEND kernel_sources kernels/kernels_sse2.cpp kernels/kernels_avx2.cpp
       kernels/kernels_avx512.cpp)
endif()
add_library(stplace_model STATIC time.cpp sun.cpp orbit.cpp attitude.cpp flight.cpp tracker.cpp
                                 rng.cpp moon.cpp slew.cpp accuracy.cpp ephemeris.cpp
                                 relay.cpp device.cpp ${kernel_sources})
target_include_directories(stplace_model PRIVATE ${PROJECT_SOURCE_DIR}/src ${RANDOM123_INCLUDE_DIR})
target_link_libraries(stplace_model PUBLIC stplace_core Threads::Threads
                      PRIVATE Eigen3::Eigen PkgConfig::ERFA stplace_warnings)
if(STPLACE_SIMD)
  target_compile_definitions(stplace_model PRIVATE STPLACE_SIMD=1)
endif()
# Without errno, sqrt is one instruction and the tracker loops vectorise; the
# value is the same correctly rounded IEEE result, and stplace never reads errno.
# No -ffast-math and no -march: results stay bit-identical on every x86-64. The
# AVX2 and AVX-512 files get their instruction sets through target attributes on
# the kernels alone, so nothing else can pick up their instructions.
target_compile_options(stplace_model PRIVATE -fno-math-errno)
# The flight's vector blocks (flight.cpp) and the Moon's runs (moon.cpp) choose values
# with selects; GCC if-converts a select over floating-point operations only when they may
# not trap. stplace never reads the floating-point exception flags, and the values are the
# same IEEE results.
set_source_files_properties(flight.cpp moon.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

# The spacecraft's structure (mesh files, the AABB tree): CGAL in this one file.
add_library(stplace_structure STATIC structure.cpp)
target_link_libraries(stplace_structure PUBLIC stplace_core PRIVATE CGAL::CGAL stplace_warnings)
