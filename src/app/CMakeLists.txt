# The use cases both front ends run (check, evaluate, map, timeline, optimize, sweep): a
# problem loaded from the user's text, the simulation or the search run on an
# ExecutionContext, the result handed to src/output to be written.
add_library(stplace_app STATIC commands.cpp requirements.cpp sweep.cpp figures.cpp)
target_include_directories(stplace_app PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace_app PUBLIC stplace_output PRIVATE stplace_warnings)
