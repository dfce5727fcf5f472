# Many flights: the joint measures, Monte Carlo with common random numbers, the
# parallel loop, the history cache and sky maps.
add_library(stplace_simulation STATIC metrics.cpp objective.cpp simulation.cpp reference.cpp parallel.cpp timeline.cpp sun_geometry.cpp
                                      skymap.cpp)
target_include_directories(stplace_simulation PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace_simulation PUBLIC stplace_model PRIVATE stplace_warnings)
target_compile_options(stplace_simulation PRIVATE -fno-math-errno)
