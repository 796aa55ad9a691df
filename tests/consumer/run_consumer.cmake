# Builds and runs one of the downstream consumer projects next to this file,
# as a user of sceto would, to check that the library can be used from outside
# its own build.  Run in script mode:
#
#   cmake -DMODE=find_package|add_subdirectory
#         -DSCETO_SOURCE_DIR=<sceto source tree>
#         -DWORK_DIR=<scratch directory, deleted and recreated>
#         [-DCXX_COMPILER=<path>] [-DGENERATOR=<name>] [-DMAKE_PROGRAM=<path>]
#         [-DEIGEN3_DIR=<dir with Eigen3Config.cmake>]
#         [-DUSE_SINGLE_INCLUDE=ON|OFF]
#         -P run_consumer.cmake
#
# find_package:     configure sceto on its own, install it into a fresh
#                   prefix, then build the consumer against that prefix only.
# add_subdirectory: build the consumer with the sceto source tree added as a
#                   subproject.
#
# Every step runs in a child process; the first one that fails stops the
# script with its command line and full output, so a ctest log is enough to
# see what went wrong.

cmake_minimum_required(VERSION 3.16)

foreach(required IN ITEMS MODE SCETO_SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${required} OR "${${required}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: -D${required}=... is required")
  endif()
endforeach()
if(NOT MODE MATCHES "^(find_package|add_subdirectory)$")
  message(FATAL_ERROR "run_consumer.cmake: unknown MODE '${MODE}' (use find_package or add_subdirectory)")
endif()
# WORK_DIR is deleted recursively, so insist on an absolute path: a relative
# or mistyped one would be resolved against whatever the working directory is.
if(NOT IS_ABSOLUTE "${WORK_DIR}")
  message(FATAL_ERROR "run_consumer.cmake: WORK_DIR must be an absolute path, got '${WORK_DIR}'")
endif()
if(NOT DEFINED USE_SINGLE_INCLUDE)
  set(USE_SINGLE_INCLUDE OFF)
endif()

set(consumer_dir "${CMAKE_CURRENT_LIST_DIR}")

# run_step(<description> <command>...): run the command, fail loudly if it fails.
function(run_step description)
  message(STATUS "${description}")
  execute_process(COMMAND ${ARGN}
    RESULT_VARIABLE result
    # Naming one variable for both streams keeps errors next to the output
    # that led up to them.
    OUTPUT_VARIABLE output
    ERROR_VARIABLE output)
  if(NOT result EQUAL 0)
    list(JOIN ARGN " " command_line)
    if(output STREQUAL "")
      set(output "(none)")
    endif()
    message(FATAL_ERROR
      "${description}: failed (${result})\n"
      "command: ${command_line}\n"
      "---- output ----\n${output}\n---- end of output ----")
  endif()
endfunction()

# Settings every configure step shares, so that the inner builds use the same
# toolchain and the same Eigen as the build that runs this test.
set(configure_args -DCMAKE_BUILD_TYPE=Release)
if(GENERATOR)
  list(APPEND configure_args -G "${GENERATOR}")
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args "-DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM}")
endif()
if(CXX_COMPILER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
if(EIGEN3_DIR)
  list(APPEND configure_args "-DEigen3_DIR=${EIGEN3_DIR}")
endif()
# Multi-configuration generators ignore CMAKE_BUILD_TYPE and need --config.
set(build_args --config Release)

# A previous run may have been interrupted or used other options; start clean
# so nothing cached from it can make this run pass.
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(consumer_build "${WORK_DIR}/consumer-build")

if(MODE STREQUAL "find_package")
  set(sceto_build "${WORK_DIR}/sceto-build")
  set(prefix "${WORK_DIR}/prefix")

  # sceto is top level here, so its tests etc. would be built by default;
  # they are not what is being tested and would only cost time.
  run_step("configure sceto"
    "${CMAKE_COMMAND}" -S "${SCETO_SOURCE_DIR}" -B "${sceto_build}" ${configure_args}
    -DSCETO_BUILD_TESTS=OFF -DSCETO_BUILD_EXAMPLES=OFF -DSCETO_BUILD_BENCHMARKS=OFF
    "-DSCETO_USE_SINGLE_INCLUDE=${USE_SINGLE_INCLUDE}")
  run_step("build sceto" "${CMAKE_COMMAND}" --build "${sceto_build}" ${build_args})
  run_step("install sceto into ${prefix}"
    "${CMAKE_COMMAND}" --install "${sceto_build}" --prefix "${prefix}" ${build_args})

  # The installed headers must be exactly the tree the option selects, so a
  # file missing from the install rules, or the wrong tree, is caught here
  # rather than by a user.
  if(USE_SINGLE_INCLUDE)
    set(header_tree "${SCETO_SOURCE_DIR}/single_include")
  else()
    set(header_tree "${SCETO_SOURCE_DIR}/include")
  endif()
  file(GLOB_RECURSE expected_headers RELATIVE "${header_tree}" "${header_tree}/sceto/*")
  file(GLOB_RECURSE installed_headers RELATIVE "${prefix}/include" "${prefix}/include/*")
  list(SORT expected_headers)
  list(SORT installed_headers)
  if(NOT expected_headers)
    message(FATAL_ERROR "no headers found under ${header_tree}/sceto")
  endif()
  if(NOT installed_headers STREQUAL expected_headers)
    message(FATAL_ERROR "installed headers differ from ${header_tree}\n"
      "expected:  ${expected_headers}\ninstalled: ${installed_headers}")
  endif()
  foreach(header IN LISTS expected_headers)
    file(SHA256 "${header_tree}/${header}" expected_hash)
    file(SHA256 "${prefix}/include/${header}" installed_hash)
    if(NOT installed_hash STREQUAL expected_hash)
      message(FATAL_ERROR "installed ${header} differs from ${header_tree}/${header}")
    endif()
  endforeach()

  run_step("configure the find_package consumer"
    "${CMAKE_COMMAND}" -S "${consumer_dir}/find_package" -B "${consumer_build}" ${configure_args}
    "-DCMAKE_PREFIX_PATH=${prefix}")

  # find_package() falls back to system locations and the package registry,
  # so a broken install could go unnoticed if another copy of sceto exists on
  # the machine.  Make sure the one just installed was used.
  file(STRINGS "${consumer_build}/CMakeCache.txt" sceto_dir_entry REGEX "^sceto_DIR:")
  string(REGEX REPLACE "^[^=]*=" "" sceto_dir "${sceto_dir_entry}")
  get_filename_component(sceto_dir "${sceto_dir}" REALPATH)
  get_filename_component(real_prefix "${prefix}" REALPATH)
  string(FIND "${sceto_dir}/" "${real_prefix}/" position)
  if(NOT position EQUAL 0)
    message(FATAL_ERROR "the consumer found sceto in '${sceto_dir}', not in the fresh install prefix ${prefix}")
  endif()
else()
  run_step("configure the add_subdirectory consumer"
    "${CMAKE_COMMAND}" -S "${consumer_dir}/add_subdirectory" -B "${consumer_build}" ${configure_args}
    "-DSCETO_SOURCE_DIR=${SCETO_SOURCE_DIR}"
    "-DSCETO_USE_SINGLE_INCLUDE=${USE_SINGLE_INCLUDE}")
endif()

run_step("build the ${MODE} consumer" "${CMAKE_COMMAND}" --build "${consumer_build}" ${build_args})

# Single-configuration generators put the program in the build directory,
# multi-configuration ones in a per-configuration subdirectory.
unset(app)
foreach(candidate IN ITEMS app app.exe Release/app Release/app.exe)
  if(EXISTS "${consumer_build}/${candidate}" AND NOT IS_DIRECTORY "${consumer_build}/${candidate}")
    set(app "${consumer_build}/${candidate}")
    break()
  endif()
endforeach()
if(NOT DEFINED app)
  message(FATAL_ERROR "the ${MODE} consumer built, but its program was not found under ${consumer_build}")
endif()
run_step("run the ${MODE} consumer" "${app}")
message(STATUS "the ${MODE} consumer works")
