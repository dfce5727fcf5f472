find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module, linking only what it tests.
function(stplace_test name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main stplace_warnings)
  target_compile_definitions(${name} PRIVATE
    STPLACE_SOURCE_DIR="${CMAKE_SOURCE_DIR}" STPLACE_BINARY="$<TARGET_FILE:stplace>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

stplace_test(test_time stplace_model)
stplace_test(test_phase stplace_model)
stplace_test(test_sun stplace_model)
stplace_test(test_orbit stplace_model)
stplace_test(test_attitude stplace_model)
stplace_test(test_tracker stplace_model)
stplace_test(test_metrics stplace_model)
stplace_test(test_simulation stplace_model)
stplace_test(test_region stplace_region)
stplace_test(test_problem stplace_problem)
stplace_test(test_cli stplace_problem)
add_dependencies(test_cli stplace)

# An independent pure-Python implementation of MODEL.md checks the binary end to end.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME reference.model_reference
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/reference/model_reference.py
                   $<TARGET_FILE:stplace>)
endif()

stplace_test(test_optimiser stplace_optimiser)
stplace_test(test_placement stplace_study)

find_package(LibXml2 REQUIRED)
stplace_test(test_figures stplace_study LibXml2::LibXml2)

# The report rendered by a real browser (Debian's chromium; scripts/test installs it).
find_program(CHROMIUM_EXECUTABLE NAMES chromium chromium-browser)
if(Python3_Interpreter_FOUND AND CHROMIUM_EXECUTABLE)
  add_test(NAME browser.report_screenshot
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/browser/report_screenshot.py
                   $<TARGET_FILE:stplace> ${CHROMIUM_EXECUTABLE}
                   ${CMAKE_SOURCE_DIR}/problems/sso500_imager.json ${CMAKE_CURRENT_BINARY_DIR}/browser)
  set_tests_properties(browser.report_screenshot PROPERTIES TIMEOUT 300)
endif()
stplace_test(test_bench stplace_study)
stplace_test(test_edge_cases stplace_study)
stplace_test(test_reference_path stplace_problem)
