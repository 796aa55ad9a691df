find_package(benchmark REQUIRED)

# x86-64-v3 (AVX2, FMA) is what current x86 machines offer; the metric's loops are written to
# vectorise, and a benchmark of baseline SSE2 code would understate what users get.
option(SCETO_BENCHMARK_X86_64_V3 "Compile the benchmarks with -march=x86-64-v3" ON)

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
  if(SCETO_BENCHMARK_X86_64_V3 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
    target_compile_options(${name} PRIVATE -march=x86-64-v3)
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
