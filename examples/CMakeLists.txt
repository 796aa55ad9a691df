find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# The scenario files become string constants in a generated header, so that the programs'
# built-in defaults are the files' exact text and need nothing at run time. Editing a file
# re-runs this at the next build.
foreach(scenario IN ITEMS cluttered_lab gamma_ablation)
  set(scenario_file "${CMAKE_CURRENT_SOURCE_DIR}/data/${scenario}.json")
  file(READ "${scenario_file}" scenario_text)
  string(FIND "${scenario_text}" ")sceto_json" delimiter_clash)
  if(NOT delimiter_clash EQUAL -1)
    message(FATAL_ERROR "${scenario_file} contains the raw-string delimiter ')sceto_json'")
  endif()
  string(TOUPPER "${scenario}" scenario_upper)
  set(SCETO_${scenario_upper}_JSON "${scenario_text}")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${scenario_file}")
endforeach()
set(sceto_generated_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
configure_file(embedded_scenarios.hpp.in "${sceto_generated_dir}/embedded_scenarios.hpp" @ONLY)

# The solver's instantiations for every supported model and basis, compiled once for all
# programs, one translation unit per model so that they build in parallel; or, with
# SCETO_PLANNER_MODELS=paper, the paper's model alone.
if(SCETO_PLANNER_MODELS STREQUAL "paper")
  set(sceto_model_planners paper_model_planner.cpp)
else()
  set(sceto_model_planners single_integrator_planner.cpp double_integrator_planner.cpp team_planner.cpp)
endif()
add_library(sceto_scenario_planner STATIC scenario_planner.cpp ${sceto_model_planners})
target_include_directories(sceto_scenario_planner PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(sceto_scenario_planner PUBLIC sceto::sceto nlohmann_json::nlohmann_json
                                             PRIVATE sceto_project_options)

foreach(program IN ITEMS sceto-plan sceto-gamma-sweep)
  string(REPLACE "-" "_" source "${program}")
  add_executable(${program} ${source}.cpp)
  target_include_directories(${program} PRIVATE "${sceto_generated_dir}")
  target_link_libraries(${program} PRIVATE sceto_scenario_planner CLI11::CLI11 sceto_project_options)
endforeach()

# A simulated Crazyflie in MuJoCo that flies plans, for the Monte-Carlo tracking study.
if(SCETO_BUILD_SIMULATION)
  # Debian's CMake package for MuJoCo 2.2.2 names an include directory of a package it does not
  # depend on (libqhull_r), so the header and library are found directly.
  find_path(SCETO_MUJOCO_INCLUDE_DIR mujoco/mujoco.h)
  find_library(SCETO_MUJOCO_LIBRARY mujoco)
  if(NOT SCETO_MUJOCO_INCLUDE_DIR OR NOT SCETO_MUJOCO_LIBRARY)
    message(FATAL_ERROR "MuJoCo not found (Debian: apt-get install libmujoco-dev); "
                        "configure with -DSCETO_BUILD_SIMULATION=OFF to build without the flight simulation")
  endif()
  add_library(sceto_flight_simulation STATIC simulation/flight_simulator.cpp)
  target_include_directories(sceto_flight_simulation PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
  target_include_directories(sceto_flight_simulation SYSTEM PUBLIC "${SCETO_MUJOCO_INCLUDE_DIR}")
  target_link_libraries(sceto_flight_simulation PUBLIC sceto::sceto Eigen3::Eigen "${SCETO_MUJOCO_LIBRARY}" PRIVATE sceto_project_options)

  add_executable(sceto-monte-carlo sceto_monte_carlo.cpp)
  target_include_directories(sceto-monte-carlo PRIVATE "${sceto_generated_dir}")
  target_link_libraries(sceto-monte-carlo PRIVATE sceto_scenario_planner sceto_flight_simulation CLI11::CLI11
                                                  sceto_project_options)
endif()

# sceto-crazyflie needs no solver: the protocol headers, the plan reader and a serial port. The
# tests fly it in-process over a pseudo-terminal, so its parts form a library of their own.
add_library(sceto_crazyflie_host STATIC serial_port.cpp serial_custom_baud.cpp)
target_include_directories(sceto_crazyflie_host PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(sceto_crazyflie_host PUBLIC sceto::sceto nlohmann_json::nlohmann_json
                                           PRIVATE sceto_project_options)
add_executable(sceto-crazyflie sceto_crazyflie.cpp)
target_link_libraries(sceto-crazyflie PRIVATE sceto_crazyflie_host CLI11::CLI11 sceto_project_options)

if(SCETO_BUILD_TESTS)
  include("${PROJECT_SOURCE_DIR}/tests/examples/cli_tests.cmake")
  include("${PROJECT_SOURCE_DIR}/tests/examples/crazyflie_cli_tests.cmake")
endif()

