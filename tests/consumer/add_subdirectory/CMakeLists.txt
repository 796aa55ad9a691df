# A downstream project that vendors the sceto source tree and adds it with
# add_subdirectory().  Configured, built and run by ../run_consumer.cmake.
cmake_minimum_required(VERSION 3.16)
project(sceto_add_subdirectory_consumer LANGUAGES CXX)

set(SCETO_SOURCE_DIR "" CACHE PATH "sceto source tree to add as a subproject")
if(NOT EXISTS "${SCETO_SOURCE_DIR}/CMakeLists.txt")
  message(FATAL_ERROR "SCETO_SOURCE_DIR='${SCETO_SOURCE_DIR}' is not a sceto source tree")
endif()

add_subdirectory("${SCETO_SOURCE_DIR}" sceto-build)

if(NOT TARGET sceto::sceto)
  message(FATAL_ERROR "add_subdirectory(sceto) did not define the target sceto::sceto")
endif()

# As a subproject sceto must stay out of the way: building its tests, examples
# or benchmarks would slow every user's build and pull in Catch2 and Google
# Benchmark, and its install rules would install sceto along with the user's
# project.
# The options are cache variables, so they are visible here; one that is not
# defined at all means it was renamed and this check would prove nothing.
foreach(option IN ITEMS SCETO_BUILD_TESTS SCETO_BUILD_EXAMPLES SCETO_BUILD_BENCHMARKS SCETO_INSTALL)
  if(NOT DEFINED ${option})
    message(FATAL_ERROR "sceto no longer defines the option ${option}; update this check")
  elseif(${option})
    message(FATAL_ERROR "${option} is ON although sceto is not the top-level project")
  endif()
endforeach()

# Same program as the find_package() consumer: both ways in must give users
# the same thing.
add_executable(app ../find_package/main.cpp)
target_link_libraries(app PRIVATE sceto::sceto)
target_compile_options(app PRIVATE -Wall -Wextra -Wpedantic -Werror)
