# The problem file: reading, validation, defaults, overrides, files; and the
# allowed mounting regions, the only target that sees CGAL.
add_library(stplace_region STATIC region.cpp)
target_link_libraries(stplace_region PUBLIC stplace_core PRIVATE CGAL::CGAL stplace_warnings)

# problem.cpp assembles the file's sections (section_*.cpp: each reads, writes back and warns
# about its blocks; sections.hpp lists them).
add_library(stplace_problem STATIC problem.cpp json_text.cpp section_orbit.cpp section_simulation.cpp
                                   section_attitude.cpp section_trackers.cpp section_spacecraft.cpp
                                   section_stars.cpp
                                   section_goals.cpp section_optimizer.cpp json_reader.cpp readers.cpp
                                   devices.cpp overrides.cpp files.cpp ccsds.cpp)
target_include_directories(stplace_problem PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace_problem PUBLIC stplace_simulation stplace_region stplace_structure stplace_optimizer
                      nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto stplace_warnings)

# CGAL's arrangements (the Boolean set operations of clear_part) keep their faces in
# in-place lists of a base type and downcast them to the arrangement's face type, which
# adds no data: CGAL's design, which UBSan's vptr check reports from CGAL's own headers.
# That one check is off for region.cpp in sanitizer builds; every other check stays.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*undefined")
  set_source_files_properties(region.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=vptr")
endif()
# Unity build (STPLACE_UNITY): each of these files reads nlohmann-json and problem.hpp and
# instantiates much of the same JSON code; compiled in two batches they read and
# instantiate it twice instead of fifteen times (docs/ci.md).
if(STPLACE_UNITY)
  set_target_properties(stplace_problem PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
