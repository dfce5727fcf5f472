# The Python module: build/python/stplace/ holds the package (__init__.py, copied) and the
# extension _stplace, importable with PYTHONPATH=build/python by the interpreter it was
# built for (Debian's /usr/bin/python3, where python3-numpy lives).
pybind11_add_module(_stplace NO_EXTRAS module.cpp)  # no LTO: the libraries it links are not LTO objects
target_link_libraries(_stplace PRIVATE stplace_app stplace_warnings)
target_include_directories(_stplace PRIVATE ${PROJECT_SOURCE_DIR}/src)
set(STPLACE_PYTHON_DIR ${PROJECT_BINARY_DIR}/python/stplace)
set_target_properties(_stplace PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${STPLACE_PYTHON_DIR})
configure_file(${PROJECT_SOURCE_DIR}/python/stplace/__init__.py ${STPLACE_PYTHON_DIR}/__init__.py
               COPYONLY)

if(STPLACE_BUILD_TESTS)
  # pytest from Debian (python3-pytest), run on the module just built; the command line
  # beside it is the truth it is compared with. No cache or bytecode in the source tree.
  add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                               ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(
    python PROPERTIES
    ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;STPLACE_CLI=$<TARGET_FILE:stplace>;STPLACE_SOURCE_DIR=${PROJECT_SOURCE_DIR};MPLBACKEND=Agg"
    TIMEOUT 600)
endif()
