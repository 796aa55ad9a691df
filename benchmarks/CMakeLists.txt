find_package(benchmark REQUIRED)
include(CheckCXXCompilerFlag)

# The benchmarks measure what the library does on the machine that builds them, so they use its
# whole instruction set: the metric's loops are written to vectorise, and the solver's
# capacitance tiles are sized for the vector registers there (8 x 16 entries with AVX-512's 32
# registers, 4 x 8 otherwise). A benchmark of baseline SSE2 code would understate what users get.
option(SCETO_BENCHMARK_NATIVE "Compile the benchmarks with -march=native" ON)
check_cxx_compiler_flag(-march=native SCETO_HAS_MARCH_NATIVE)

# Whole solves under the sanitizers time nothing useful, and bench_solve instantiates the solver
# for teams of up to eight robots, the costliest compile of all: the sanitized build leaves it
# out, while the solver's own tests run there.
set(sceto_benchmarks bench_metric)
if(NOT SCETO_SANITIZE)
  list(APPEND sceto_benchmarks bench_solve)
endif()
foreach(name IN LISTS sceto_benchmarks)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE sceto::sceto benchmark::benchmark sceto_project_options)
  if(SCETO_BENCHMARK_NATIVE AND SCETO_HAS_MARCH_NATIVE)
    target_compile_options(${name} PRIVATE -march=native)
    # GCC 12 warns of uninitialised variables inside its own AVX-512 intrinsics, wherever Eigen
    # uses them (GCC bug 105593, fixed in later releases).
    if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
      target_compile_options(${name} PRIVATE -Wno-uninitialized -Wno-maybe-uninitialized)
    endif()
  endif()
endforeach()
if(TARGET bench_solve)
  # The solve benchmarks plan in the cluttered lab, whose obstacles the tests keep as a fixture.
  target_include_directories(bench_solve PRIVATE "${PROJECT_SOURCE_DIR}/tests")
  target_compile_definitions(bench_solve PRIVATE SCETO_TEST_FIXTURES="${PROJECT_SOURCE_DIR}/tests/fixtures")
endif()

# Short runs, so that the suite checks the benchmarks still work.
if(SCETO_BUILD_TESTS)
  add_test(NAME bench_metric.smoke COMMAND bench_metric --benchmark_min_time=0.001)
  if(TARGET bench_solve)
    add_test(NAME bench_solve.smoke COMMAND bench_solve --benchmark_filter=first-order)
  endif()
endif()
