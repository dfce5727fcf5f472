# Derivative-free search with NLopt over any black box: knows nothing of orbits.
add_library(stplace_optimizer STATIC optimizer.cpp)
target_link_libraries(stplace_optimizer PUBLIC stplace_core PRIVATE NLopt::nlopt stplace_warnings)
