# The physics of one flight, by domain (docs/architecture.md): environment/ (time, Sun,
# Moon, relays), dynamics/ (orbit, attitude, slews, the flight and its history), sensors/
# (trackers, devices, accuracy), kernels/ (the trackers' and devices' tests on a history: one template,
# one file per instruction set); structure/ is a library of its own (CGAL).
set(kernel_sources kernels/devices.cpp kernels/dispatch.cpp kernels/kernels_scalar.cpp
    kernels/placement_tests.cpp
    kernels/delivery.cpp)
if(STPLACE_SIMD)
  list(APPEND kernel_sources kernels/kernels_sse2.cpp kernels/kernels_avx2.cpp
       kernels/kernels_avx512.cpp)
endif()
add_library(stplace_model STATIC
  rng.cpp
  environment/time.cpp environment/sun.cpp environment/moon.cpp environment/relay.cpp
  environment/stars.cpp
  dynamics/orbit.cpp dynamics/attitude.cpp dynamics/slew.cpp dynamics/ephemeris.cpp
  dynamics/flight.cpp dynamics/flight_block.cpp dynamics/guidance.cpp
  dynamics/attitude_motion.cpp dynamics/drive.cpp dynamics/history.cpp dynamics/orbit_summary.cpp dynamics/slew_summary.cpp
  sensors/tracker.cpp sensors/accuracy.cpp sensors/device.cpp
  ${kernel_sources})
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
# The flight's vector blocks (dynamics/flight_block.cpp, flight.cpp) and the Moon's runs (environment/moon.cpp) choose values
# with selects; GCC if-converts a select over floating-point operations only when they may
# not trap. stplace never reads the floating-point exception flags, and the values are the
# same IEEE results.
set_source_files_properties(dynamics/flight.cpp dynamics/flight_block.cpp environment/moon.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)

# The spacecraft's structure (mesh files, the AABB tree): CGAL in this one file.
add_library(stplace_structure STATIC structure/structure.cpp structure/parts.cpp)
target_link_libraries(stplace_structure PUBLIC stplace_core PRIVATE CGAL::CGAL stplace_warnings)
