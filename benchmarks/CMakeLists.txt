find_package(benchmark REQUIRED)

# x86-64-v3 (AVX2, FMA) is what current x86 machines offer; the metric's loops are written to
# vectorise, and a benchmark of baseline SSE2 code would understate what users get.
option(SCETO_BENCHMARK_X86_64_V3 "Compile the benchmarks with -march=x86-64-v3" ON)

add_executable(bench_metric bench_metric.cpp)
target_link_libraries(bench_metric PRIVATE sceto::sceto benchmark::benchmark sceto_project_options)
if(SCETO_BENCHMARK_X86_64_V3 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_compile_options(bench_metric PRIVATE -march=x86-64-v3)
endif()

# A short run of every benchmark, so that the suite checks they still work.
if(SCETO_BUILD_TESTS)
  add_test(NAME bench_metric.smoke COMMAND bench_metric --benchmark_min_time=0.001)
endif()
