# A placement study: the placement problem, its adapter to the optimiser, the
# evaluation journal and the benchmark of optimiser settings.
add_library(stplace_search STATIC placement.cpp study.cpp journal.cpp bench.cpp)
target_include_directories(stplace_search PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace_search PUBLIC stplace_problem PRIVATE stplace_warnings)
# Unity build (STPLACE_UNITY, as src/problem's): one batch.
if(STPLACE_UNITY)
  set_target_properties(stplace_search PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 4)
endif()
