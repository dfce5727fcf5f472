# What the commands print and draw: JSON and text results, CSV, SVG figures and
# the HTML study report (the use cases that produce them are src/app's).
add_library(stplace_output STATIC drawing.cpp report.cpp device_report.cpp figures.cpp
                                  plot.cpp study_report.cpp
                                  bench_report.cpp map_report.cpp sky_chart.cpp view.cpp)
target_include_directories(stplace_output PRIVATE ${PROJECT_SOURCE_DIR}/src
                                                  ${CMAKE_CURRENT_BINARY_DIR}/generated)
# The 3-D view's script (view/view.js) becomes a string in the binary; CMake configures it
# again when the script changes.
file(READ ${CMAKE_CURRENT_SOURCE_DIR}/view/view.js STPLACE_VIEW_JS)
configure_file(view/view_js.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/view_js.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS view/view.js)
target_link_libraries(stplace_output PUBLIC stplace_search PRIVATE stplace_warnings)
# Unity build (STPLACE_UNITY, as src/problem's): two batches, so that both cores have one.
if(STPLACE_UNITY)
  set_target_properties(stplace_output PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 5)
endif()
