# The command line: parsing and dispatch over the library; MPI (Open MPI) for sweeps over
# ranks when CMake finds it (mpi_sweep.cpp is the only file that includes mpi.h).
add_executable(stplace main.cpp mpi_sweep.cpp)
target_include_directories(stplace PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(stplace PRIVATE stplace_app CLI11::CLI11 stplace_warnings)
if(STPLACE_MPI)
  target_compile_definitions(stplace PRIVATE STPLACE_MPI=1)
  target_link_libraries(stplace PRIVATE MPI::MPI_CXX)
endif()
set_target_properties(stplace PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
