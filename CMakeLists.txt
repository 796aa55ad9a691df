cmake_minimum_required(VERSION 3.16)

project(sceto VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Safety-critical ergodic trajectory optimization with discrete-time control barrier functions")

if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(SCETO_IS_TOP_LEVEL ON)
else()
  set(SCETO_IS_TOP_LEVEL OFF)
endif()

option(SCETO_BUILD_TESTS "Build the sceto test suite" ${SCETO_IS_TOP_LEVEL})
option(SCETO_BUILD_EXAMPLES "Build the sceto example programs" ${SCETO_IS_TOP_LEVEL})
option(SCETO_BUILD_BENCHMARKS "Build the sceto microbenchmarks" ${SCETO_IS_TOP_LEVEL})
option(SCETO_BUILD_SIMULATION "Build the MuJoCo flight simulation and its Monte-Carlo study (needs MuJoCo)"
       ${SCETO_BUILD_EXAMPLES})
option(SCETO_USE_SINGLE_INCLUDE "Compile our programs against single_include/ instead of include/" OFF)
option(SCETO_SANITIZE "Build our programs with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SCETO_INSTALL "Generate the install target" ${SCETO_IS_TOP_LEVEL})
# Compiling the solver for every model and basis the example programs accept takes minutes;
# "paper" builds the paper's model alone (a single integrator, 8 x 8 modes), for a first plan.
set(SCETO_PLANNER_MODELS all CACHE STRING
    "Models the example programs plan: all, or paper (a single integrator with 8 modes per axis only)")
set_property(CACHE SCETO_PLANNER_MODELS PROPERTY STRINGS all paper)
if(NOT SCETO_PLANNER_MODELS MATCHES "^(all|paper)$")
  message(FATAL_ERROR "SCETO_PLANNER_MODELS must be 'all' or 'paper', got '${SCETO_PLANNER_MODELS}'")
endif()
if(SCETO_PLANNER_MODELS STREQUAL "paper" AND SCETO_BUILD_TESTS)
  message(FATAL_ERROR "SCETO_PLANNER_MODELS=paper builds the programs for one model, but the tests need every "
                      "model: add -DSCETO_BUILD_TESTS=OFF, or build all models")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(GNUInstallDirs)

if(SCETO_USE_SINGLE_INCLUDE)
  set(SCETO_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/single_include")
else()
  set(SCETO_INCLUDE_DIR "${PROJECT_SOURCE_DIR}/include")
endif()

add_library(sceto INTERFACE)
add_library(sceto::sceto ALIAS sceto)
target_compile_features(sceto INTERFACE cxx_std_17)
target_include_directories(sceto INTERFACE
  $<BUILD_INTERFACE:${SCETO_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sceto INTERFACE Eigen3::Eigen)

if(SCETO_IS_TOP_LEVEL)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
  endif()
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
endif()

# Settings for programs that belong to this project (tests, examples, benchmarks): the
# sanitizers when asked for, and warnings as errors. Third-party code compiled into our
# programs (the Catch2 main) takes the sanitizers only.
add_library(sceto_sanitizer_options INTERFACE)
if(SCETO_SANITIZE)
  target_compile_options(sceto_sanitizer_options INTERFACE
    -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(sceto_sanitizer_options INTERFACE -fsanitize=address,undefined)
endif()
add_library(sceto_project_options INTERFACE)
target_compile_options(sceto_project_options INTERFACE -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(sceto_project_options INTERFACE sceto_sanitizer_options)

if(SCETO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SCETO_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SCETO_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()

if(SCETO_INSTALL)
  include(CMakePackageConfigHelpers)
  set(SCETO_CMAKE_DIR "${CMAKE_INSTALL_DATADIR}/cmake/sceto")
  install(DIRECTORY "${SCETO_INCLUDE_DIR}/sceto" DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}"
    FILES_MATCHING PATTERN "*.hpp")
  install(TARGETS sceto EXPORT scetoTargets)
  install(EXPORT scetoTargets NAMESPACE sceto:: DESTINATION "${SCETO_CMAKE_DIR}")
  configure_package_config_file(cmake/scetoConfig.cmake.in
    "${PROJECT_BINARY_DIR}/scetoConfig.cmake" INSTALL_DESTINATION "${SCETO_CMAKE_DIR}")
  # A header-only library fits any architecture.
  write_basic_package_version_file("${PROJECT_BINARY_DIR}/scetoConfigVersion.cmake"
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES "${PROJECT_BINARY_DIR}/scetoConfig.cmake" "${PROJECT_BINARY_DIR}/scetoConfigVersion.cmake"
    DESTINATION "${SCETO_CMAKE_DIR}")
  install(FILES LICENSE DESTINATION "${CMAKE_INSTALL_DATADIR}/doc/sceto")
endif()
