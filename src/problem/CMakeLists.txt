# The problem file: reading, validation, defaults, overrides, files; and the
# allowed mounting regions, the only target that sees CGAL.
add_library(stplace_region STATIC region.cpp)
target_link_libraries(stplace_region PUBLIC stplace_core PRIVATE CGAL::CGAL stplace_warnings)

add_library(stplace_problem STATIC problem.cpp json_reader.cpp overrides.cpp files.cpp)
target_include_directories(stplace_problem PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace_problem PUBLIC stplace_simulation stplace_region stplace_structure stplace_optimiser
                      nlohmann_json::nlohmann_json PRIVATE OpenSSL::Crypto stplace_warnings)
