# What every layer may use: the input error and the program's version. The version names
# the commit built (git describe), regenerated at every build, not only at configure time.
set(STPLACE_VERSION_SOURCE ${PROJECT_BINARY_DIR}/generated/version.cpp)
set(STPLACE_VERSION_ARGS -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DIN=${CMAKE_CURRENT_SOURCE_DIR}/version.cpp.in -DOUT=${STPLACE_VERSION_SOURCE}
    -DPROJECT_VERSION=${PROJECT_VERSION})
execute_process(COMMAND ${CMAKE_COMMAND} ${STPLACE_VERSION_ARGS}
                        -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake)
add_custom_target(stplace_version
                  COMMAND ${CMAKE_COMMAND} ${STPLACE_VERSION_ARGS}
                          -P ${CMAKE_CURRENT_SOURCE_DIR}/version.cmake
                  BYPRODUCTS ${STPLACE_VERSION_SOURCE}
                  COMMENT "stplace: the version of the commit being built")

add_library(stplace_core STATIC ${STPLACE_VERSION_SOURCE})
add_dependencies(stplace_core stplace_version)
target_include_directories(stplace_core PUBLIC ${PROJECT_SOURCE_DIR}/include)
target_link_libraries(stplace_core PRIVATE stplace_warnings)
