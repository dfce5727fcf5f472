# Run at every build (the stplace_version target): writes the version source from the
# commit being built, and touches it only when that changes, so a new commit or a change
# from clean to dirty relinks, and nothing else does.
#   cmake -DSOURCE_DIR=... -DIN=version.cpp.in -DOUT=.../version.cpp -DPROJECT_VERSION=x.y.z -P version.cmake
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE STPLACE_GIT_DESCRIBE
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT STPLACE_GIT_DESCRIBE)
  set(STPLACE_GIT_DESCRIBE "unknown")
endif()
configure_file(${IN} ${OUT}.new @ONLY)
execute_process(COMMAND ${CMAKE_COMMAND} -E copy_if_different ${OUT}.new ${OUT})
file(REMOVE ${OUT}.new)
