# A downstream project that uses an installed sceto through find_package().
# Configured, built and run by ../run_consumer.cmake, which points
# CMAKE_PREFIX_PATH at a fresh install prefix.
cmake_minimum_required(VERSION 3.16)
project(sceto_find_package_consumer LANGUAGES CXX)

find_package(sceto 0.1 REQUIRED)
# Printed so that a failing run shows which installation was picked up.
message(STATUS "Found sceto ${sceto_VERSION} in ${sceto_DIR}")

add_executable(app main.cpp)
target_link_libraries(app PRIVATE sceto::sceto)
# Nothing else sets the language standard: sceto::sceto must carry C++17 to
# its users on its own.  Warnings are errors so that anything the package
# drags into a user's build (bad flags, definitions) fails the test.
target_compile_options(app PRIVATE -Wall -Wextra -Wpedantic -Werror)
