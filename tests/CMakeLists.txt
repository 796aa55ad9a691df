find_package(Catch2 2.13 REQUIRED)
find_package(Threads REQUIRED)

# One Catch2 main for every test program, compiled once; it is Catch2's code, not ours, so
# it takes the sanitizers but not our warning flags.
add_library(sceto_test_main OBJECT main.cpp)
target_link_libraries(sceto_test_main PUBLIC Catch2::Catch2 sceto_sanitizer_options)

# Against the single header, each test's #include <sceto/x.hpp> resolves to a shim that
# includes the single header, so the same tests check the amalgamated file alone.
set(sceto_test_include_dirs "${CMAKE_CURRENT_SOURCE_DIR}")
if(SCETO_USE_SINGLE_INCLUDE)
  set(shim_dir "${CMAKE_CURRENT_BINARY_DIR}/single_include_shims")
  file(GLOB_RECURSE sceto_headers RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/sceto/*.hpp")
  foreach(header IN LISTS sceto_headers)
    if(NOT header STREQUAL "sceto/sceto.hpp")
      file(WRITE "${shim_dir}/${header}" "#pragma once\n#include <sceto/sceto.hpp>\n")
    endif()
  endforeach()
  list(APPEND sceto_test_include_dirs "${shim_dir}")
endif()

# Replaces global operator new to count allocations; linked into the tests that assert none.
add_library(sceto_allocation_counter OBJECT allocation_counter.cpp)
target_link_libraries(sceto_allocation_counter PUBLIC sceto_project_options)

# sceto_add_test(name source [test arguments...]) builds one test program per header and
# registers it with ctest.
function(sceto_add_test name source)
  add_executable(${name} ${source} $<TARGET_OBJECTS:sceto_test_main>)
  target_link_libraries(${name} PRIVATE sceto::sceto Catch2::Catch2 sceto_project_options)
  target_include_directories(${name} PRIVATE ${sceto_test_include_dirs})
  target_compile_definitions(${name} PRIVATE
    SCETO_TEST_FIXTURES="${CMAKE_CURRENT_SOURCE_DIR}/fixtures"
    SCETO_PROJECT_VERSION="${PROJECT_VERSION}")
  add_test(NAME ${name} COMMAND ${name} --order rand --rng-seed 20230529 ${ARGN})
endfunction()

sceto_add_test(test_version test_version.cpp)
sceto_add_test(test_basis test_basis.cpp)
sceto_add_test(test_measure test_measure.cpp)
sceto_add_test(test_metric test_metric.cpp)
target_sources(test_metric PRIVATE $<TARGET_OBJECTS:sceto_allocation_counter>)
sceto_add_test(test_workspace test_workspace.cpp)
sceto_add_test(test_dynamics test_dynamics.cpp)
sceto_add_test(test_team test_team.cpp)
sceto_add_test(test_barrier test_barrier.cpp)
sceto_add_test(test_problem test_problem.cpp)
sceto_add_test(test_certificate test_certificate.cpp)
sceto_add_test(test_dense_problem test_dense_problem.cpp)
sceto_add_test(test_solver_settings test_solver_settings.cpp)
# The full-size lab solves take seconds each, and ten times that under the sanitizers, so the
# sanitized run keeps the short-horizon solve and leaves the full-size ones to the optimised run.
if(SCETO_SANITIZE)
  sceto_add_test(test_solver test_solver.cpp "~[lab]")
else()
  # The twenty random lab plans take the longest, so they run as a test of their own, beside the rest.
  sceto_add_test(test_solver test_solver.cpp "~[pairs]")
  add_test(NAME test_solver.random_pairs COMMAND test_solver --order rand --rng-seed 20230529 "[pairs]")
endif()
target_sources(test_solver PRIVATE $<TARGET_OBJECTS:sceto_allocation_counter>)

sceto_add_test(test_block_tridiagonal detail/test_block_tridiagonal.cpp)
sceto_add_test(test_condensed_block_tridiagonal detail/test_condensed_block_tridiagonal.cpp)
sceto_add_test(test_lower_cross_product detail/test_lower_cross_product.cpp)
sceto_add_test(test_gram_rows detail/test_gram_rows.cpp)
sceto_add_test(test_buffer_arena detail/test_buffer_arena.cpp)
sceto_add_test(test_trig detail/test_trig.cpp)
sceto_add_test(test_symmetric_spectrum detail/test_symmetric_spectrum.cpp)
sceto_add_test(test_quadrature detail/test_quadrature.cpp)
sceto_add_test(test_transcription detail/test_transcription.cpp)
sceto_add_test(test_segment_minimum detail/test_segment_minimum.cpp)
sceto_add_test(test_step_path detail/test_step_path.cpp)
sceto_add_test(test_validation detail/test_validation.cpp)

# The examples' own headers where a number they report needs a check of its own.
if(SCETO_BUILD_EXAMPLES)
  sceto_add_test(test_workspace_excursion examples/test_workspace_excursion.cpp)
  target_link_libraries(test_workspace_excursion PRIVATE sceto_scenario_planner)
endif()

# The MuJoCo flight simulation of the examples.
if(SCETO_BUILD_EXAMPLES AND SCETO_BUILD_SIMULATION)
  foreach(name IN ITEMS crazyflie_parameters dsl_pid_controller crazyflie_world flight_simulator)
    sceto_add_test(test_${name} simulation/test_${name}.cpp)
    target_link_libraries(test_${name} PRIVATE sceto_flight_simulation)
  endforeach()
endif()

# The Crazyflie protocol layer, one test per header.
foreach(header IN ITEMS little_endian crtp setpoints high_level cpx syslink packet_description)
  sceto_add_test(test_crazyflie_${header} crazyflie/test_${header}.cpp)
endforeach()
# Payload limits of fixed-size packets hold at compile time: 30 CRTP bytes compile, 31 do not.
add_test(NAME crazyflie.payload_limit_at_compile_time
  COMMAND "${CMAKE_COMMAND}" "-DCOMPILER=${CMAKE_CXX_COMPILER}" "-DINCLUDE_DIR=${SCETO_INCLUDE_DIR}"
          "-DEIGEN_INCLUDE_DIRS=$<JOIN:$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>,|>"
          "-DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/crazyflie/payload_limit.cpp"
          -P "${CMAKE_CURRENT_SOURCE_DIR}/crazyflie/check_payload_limit.cmake")
# The flight over a pseudo-terminal, in-process, with the program's own link and serial port.
if(SCETO_BUILD_EXAMPLES)
  sceto_add_test(test_crazyflie_flight crazyflie/test_flight.cpp)
  target_link_libraries(test_crazyflie_flight PRIVATE sceto_crazyflie_host Threads::Threads)
  set_tests_properties(test_crazyflie_flight PROPERTIES TIMEOUT 60)
endif()

# The metric's vectorised trigonometry must stay exact under the flags users reach for.
foreach(name IN ITEMS test_trig test_metric)
  get_target_property(sources ${name} SOURCES)
  list(FILTER sources EXCLUDE REGEX "TARGET_OBJECTS")
  sceto_add_test(${name}_fast_math ${sources})
  target_compile_options(${name}_fast_math PRIVATE -ffast-math)
endforeach()
target_sources(test_metric_fast_math PRIVATE $<TARGET_OBJECTS:sceto_allocation_counter>)

# The usage example in README.md, compiled and run as it stands there.
file(READ "${PROJECT_SOURCE_DIR}/README.md" sceto_readme)
string(REGEX MATCH "```cpp\n(.*)```\n\nWith CMake" sceto_readme_match "${sceto_readme}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "README.md has no C++ usage example before 'With CMake'")
endif()
file(WRITE "${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp" "${CMAKE_MATCH_1}")
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/README.md")
add_executable(readme_example "${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp")
target_link_libraries(readme_example PRIVATE sceto::sceto sceto_project_options)
add_test(NAME readme_example COMMAND readme_example)

# Every public header compiles on its own (the single header is one file by construction).
if(NOT SCETO_USE_SINGLE_INCLUDE)
  file(GLOB sceto_public_headers RELATIVE "${PROJECT_SOURCE_DIR}/include" "${PROJECT_SOURCE_DIR}/include/sceto/*.hpp"
       "${PROJECT_SOURCE_DIR}/include/sceto/crazyflie/*.hpp")
  set(sceto_header_sources)
  foreach(header IN LISTS sceto_public_headers)
    string(MAKE_C_IDENTIFIER "${header}" header_id)
    set(source "${CMAKE_CURRENT_BINARY_DIR}/self_contained/${header_id}.cpp")
    file(WRITE "${source}" "#include <${header}>\n#include <${header}>\n")
    list(APPEND sceto_header_sources "${source}")
  endforeach()
  add_library(sceto_headers_self_contained OBJECT ${sceto_header_sources})
  target_link_libraries(sceto_headers_self_contained PRIVATE sceto::sceto sceto_project_options)
endif()

include("${CMAKE_CURRENT_SOURCE_DIR}/packaging.cmake")
