# Tests that sceto works as a package, from the point of view of its users
# rather than of its own build: the single header is up to date, an installed
# sceto can be found with find_package(), and a vendored source tree can be
# added with add_subdirectory().  Included from tests/CMakeLists.txt.
#
# The consumer tests configure and build separate projects, so they take
# seconds rather than milliseconds; `ctest -LE packaging` skips them.

find_package(Python3 COMPONENTS Interpreter REQUIRED)

add_test(NAME packaging.amalgamation_current
  COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/scripts/amalgamate.py" --check)

# Hand the consumer builds the toolchain and Eigen this build uses, so that
# they test the same configuration and do not fail by finding something else.
if(SCETO_USE_SINGLE_INCLUDE)
  set(_sceto_use_single_include ON)
else()
  set(_sceto_use_single_include OFF)
endif()
set(_sceto_consumer_args
  "-DSCETO_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "-DCXX_COMPILER=${CMAKE_CXX_COMPILER}"
  "-DGENERATOR=${CMAKE_GENERATOR}"
  "-DUSE_SINGLE_INCLUDE=${_sceto_use_single_include}")
if(CMAKE_MAKE_PROGRAM)
  list(APPEND _sceto_consumer_args "-DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}")
endif()
if(Eigen3_DIR)
  list(APPEND _sceto_consumer_args "-DEIGEN3_DIR=${Eigen3_DIR}")
endif()

# Each mode gets its own scratch directory so that the tests can run in
# parallel (ctest -j).
foreach(_sceto_mode IN ITEMS find_package add_subdirectory)
  add_test(NAME packaging.${_sceto_mode}_consumer
    COMMAND "${CMAKE_COMMAND}" ${_sceto_consumer_args}
      "-DMODE=${_sceto_mode}"
      "-DWORK_DIR=${PROJECT_BINARY_DIR}/packaging/${_sceto_mode}"
      -P "${CMAKE_CURRENT_LIST_DIR}/consumer/run_consumer.cmake")
  set_tests_properties(packaging.${_sceto_mode}_consumer PROPERTIES TIMEOUT 600)
endforeach()

set_tests_properties(
  packaging.amalgamation_current
  packaging.find_package_consumer
  packaging.add_subdirectory_consumer
  PROPERTIES LABELS packaging)

unset(_sceto_use_single_include)
unset(_sceto_consumer_args)
unset(_sceto_mode)
