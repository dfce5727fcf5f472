find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module, in the folder of its layer, linking only what it tests.
function(stplace_test path)
  get_filename_component(name ${path} NAME_WE)
  add_executable(${name} ${path})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main stplace_warnings)
  target_compile_definitions(${name} PRIVATE
    STPLACE_SOURCE_DIR="${PROJECT_SOURCE_DIR}" STPLACE_BINARY="$<TARGET_FILE:stplace>"
    $<$<BOOL:${STPLACE_SIMD}>:STPLACE_SIMD=1>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

# No layer includes a layer above it (docs/architecture.md).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME architecture.layers
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/architecture/check_layers.py
                   ${PROJECT_SOURCE_DIR})
endif()

stplace_test(model/test_time.cpp stplace_model)
stplace_test(model/test_phase.cpp stplace_model)
stplace_test(model/test_sun.cpp stplace_model)
stplace_test(model/test_orbit.cpp stplace_model)
stplace_test(model/test_attitude.cpp stplace_model)
stplace_test(model/test_tracker.cpp stplace_model)
stplace_test(model/test_moon.cpp stplace_model)
stplace_test(model/test_datasheet.cpp stplace_model)
stplace_test(model/test_slew.cpp stplace_model)
stplace_test(model/test_flight_slew.cpp stplace_model)
stplace_test(model/test_delivery.cpp stplace_model)
stplace_test(model/test_accuracy.cpp stplace_model)
stplace_test(model/test_structure.cpp stplace_structure)
stplace_test(model/test_ephemeris.cpp stplace_model)
stplace_test(model/test_device.cpp stplace_model)
stplace_test(simulation/test_metrics.cpp stplace_simulation)
stplace_test(simulation/test_simulation.cpp stplace_simulation)
stplace_test(simulation/test_accuracy_measures.cpp stplace_simulation)
stplace_test(simulation/test_devices.cpp stplace_simulation)
stplace_test(simulation/test_reference_path.cpp stplace_output)
stplace_test(problem/test_region.cpp stplace_region stplace_model)
stplace_test(problem/test_problem.cpp stplace_problem)
stplace_test(problem/test_ccsds.cpp stplace_output)
stplace_test(optimiser/test_optimiser.cpp stplace_optimiser)
stplace_test(search/test_placement.cpp stplace_search)
stplace_test(search/test_devices_search.cpp stplace_search)
stplace_test(search/test_team.cpp stplace_search)
stplace_test(search/test_bench.cpp stplace_output)
stplace_test(search/test_edge_cases.cpp stplace_output)
find_package(LibXml2 REQUIRED)
stplace_test(output/test_figures.cpp stplace_output LibXml2::LibXml2)
stplace_test(output/test_sweep.cpp stplace_output)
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
                   ${PROJECT_SOURCE_DIR}/problems/sso500_imager.json ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(browser.report_screenshot PROPERTIES TIMEOUT 300)
endif()
