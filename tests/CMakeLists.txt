find_package(GTest REQUIRED)
include(GoogleTest)

# The heavy headers every test reads (GoogleTest, nlohmann-json, the standard library)
# precompiled once and reused by every test program: the same flags, so one PCH serves all
# (docs/ci.md measures what it saves). Its owner is a program like the tests (an empty
# one), so that it has their flags: -fPIE, the warnings, the definitions.
add_executable(stplace_test_pch pch.cpp)
target_link_libraries(stplace_test_pch PRIVATE GTest::gtest_main nlohmann_json::nlohmann_json
                      stplace_warnings)
function(stplace_test_flags target)
  target_compile_options(${target} PRIVATE ${STPLACE_TEST_OPTIMIZATION})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${target} PRIVATE
    STPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STPLACE_BINARY="$<TARGET_FILE:stplace>"
    $<$<BOOL:${STPLACE_SIMD}>:STPLACE_SIMD=1>)
endfunction()
stplace_test_flags(stplace_test_pch)
if(STPLACE_PRECOMPILED_HEADERS)
  target_precompile_headers(stplace_test_pch PRIVATE
    <gtest/gtest.h> <nlohmann/json.hpp> <algorithm> <cmath> <cstdint> <filesystem> <fstream>
    <functional> <map> <optional> <sstream> <stdexcept> <string> <vector>)
endif()

# One test program per module, in the folder of its layer, linking only what it tests.
# Its tests carry the layer as a ctest label (ctest -L model), and the layer's target
# builds its programs alone (ninja tests_model). The programs that link the model and
# simulation layers alone (where STPLACE_SIMD changes code; not CGAL's region and
# structure, which it does not) belong to tests_portable, what scripts/test --portable
# builds and runs.
add_custom_target(tests_portable)
function(stplace_test path)
  get_filename_component(name ${path} NAME_WE)
  # The layer is the first folder (model/dynamics/test_orbit.cpp: model).
  string(REGEX REPLACE "/.*" "" layer ${path})
  add_executable(${name} ${path})
  stplace_test_flags(${name})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main stplace_warnings)
  if(STPLACE_PRECOMPILED_HEADERS)
    target_precompile_headers(${name} REUSE_FROM stplace_test_pch)
  endif()
  # One label a test (gtest_discover_tests takes no list): the layer, or the layer and
  # "-portable" (ctest -L model matches both, ctest -L portable the second).
  set(label ${layer})
  set(above ${ARGN})
  list(REMOVE_ITEM above stplace_model stplace_simulation)
  if(NOT above)
    set(label ${layer}-portable)
    add_dependencies(tests_portable ${name})
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${label})
  if(NOT TARGET tests_${layer})
    add_custom_target(tests_${layer})
  endif()
  add_dependencies(tests_${layer} ${name})
endfunction()

# No layer includes a layer above it (docs/architecture.md); every path of the tree that a
# comment, a doc or a script names exists (files that move take their pointers with them).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME architecture.layers
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
                   ${PROJECT_SOURCE_DIR})
  add_test(NAME architecture.paths
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_paths.py
                   ${PROJECT_SOURCE_DIR})
endif()

stplace_test(model/environment/test_time.cpp stplace_model)
stplace_test(model/dynamics/test_phase.cpp stplace_model)
stplace_test(model/environment/test_sun.cpp stplace_model)
stplace_test(model/dynamics/test_orbit.cpp stplace_model)
stplace_test(model/dynamics/test_attitude.cpp stplace_model)
stplace_test(model/sensors/test_tracker.cpp stplace_model)
stplace_test(model/kernels/test_kernels.cpp stplace_model)
stplace_test(model/environment/test_moon.cpp stplace_model)
stplace_test(model/environment/test_stars.cpp stplace_model)
stplace_test(model/sensors/test_datasheet.cpp stplace_model)
stplace_test(model/dynamics/test_slew.cpp stplace_model)
stplace_test(model/dynamics/test_guidance.cpp stplace_model)
stplace_test(model/dynamics/test_flight_slew.cpp stplace_model)
stplace_test(model/dynamics/test_yaw.cpp stplace_model)
stplace_test(model/dynamics/test_drive.cpp stplace_model)
stplace_test(model/sensors/test_delivery.cpp stplace_model)
stplace_test(model/sensors/test_accuracy.cpp stplace_model)
stplace_test(model/structure/test_structure.cpp stplace_structure)
stplace_test(model/structure/test_parts.cpp stplace_structure)
stplace_test(model/dynamics/test_ephemeris.cpp stplace_model)
stplace_test(model/sensors/test_device.cpp stplace_model)
stplace_test(simulation/test_metrics.cpp stplace_simulation)
stplace_test(simulation/test_simulation.cpp stplace_simulation)
stplace_test(simulation/test_accuracy_measures.cpp stplace_simulation)
stplace_test(simulation/test_devices.cpp stplace_simulation)
stplace_test(simulation/test_timeline.cpp stplace_simulation)
stplace_test(simulation/test_sun_geometry.cpp stplace_simulation)
stplace_test(simulation/test_reference_path.cpp stplace_output)
stplace_test(problem/test_region.cpp stplace_region stplace_model)
stplace_test(problem/test_problem.cpp stplace_problem)
stplace_test(problem/test_ccsds.cpp stplace_app)
stplace_test(optimizer/test_optimizer.cpp stplace_optimizer)
stplace_test(search/test_placement.cpp stplace_search)
stplace_test(search/test_devices_search.cpp stplace_search)
stplace_test(search/test_team.cpp stplace_search)
stplace_test(search/test_bench.cpp stplace_output)
stplace_test(search/test_edge_cases.cpp stplace_output)
find_package(LibXml2 REQUIRED)
stplace_test(output/test_figures.cpp stplace_app LibXml2::LibXml2)
stplace_test(app/test_sweep.cpp stplace_app)
# MPI: a sweep's files the same bytes on 1, 2, 3 and 10 ranks and after a killed rank;
# evaluate --mpi-replications the same JSON as one process.
if(STPLACE_MPI)
  add_test(NAME cli.mpi
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_mpi.sh $<TARGET_FILE:stplace>
                   ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE})
  set_tests_properties(cli.mpi PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
endif()
stplace_test(cli/test_cli.cpp stplace_problem)
add_dependencies(test_cli stplace)

# problems/README.md's facts table says what the problem files say.
if(Python3_Interpreter_FOUND)
  add_test(NAME docs.problems_table
           COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/problems-table --check)
endif()

# An independent pure-Python implementation of docs/model.md checks the binary end to end.
if(Python3_Interpreter_FOUND)
  add_test(NAME reference.model_reference
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/cli/reference/model_reference.py
                   $<TARGET_FILE:stplace>)
endif()

# The report rendered by a real browser (Debian's chromium; scripts/test installs it).
find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
if(Python3_Interpreter_FOUND AND CHROMIUM_EXECUTABLE)
  add_test(NAME browser.report_screenshot
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/output/browser/report_screenshot.py
                   $<TARGET_FILE:stplace> ${CHROMIUM_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/problems ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(browser.report_screenshot PROPERTIES TIMEOUT 300)
  # The 3-D view (stplace view) with WebGL through SwiftShader.
  add_test(NAME browser.view
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/output/browser/view_check.py
                   $<TARGET_FILE:stplace> ${CHROMIUM_EXECUTABLE}
                   ${PROJECT_SOURCE_DIR}/problems ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(browser.view PROPERTIES TIMEOUT 300)
else()
  message(STATUS "Chromium not found: the browser tests (the report's layout, the 3-D view) "
                 "are skipped; scripts/deps installs it")
endif()
