# cmake -DCOMPILER=... -DINCLUDE_DIR=... -DEIGEN_INCLUDE_DIRS=a|b -DSOURCE=... -P check_payload_limit.cmake
# Payloads at the limits compile; one byte more fails with the library's own static_assert
# message, not with some other error.
function(compile crtp cpx result_var output_var)
  set(eigen_flags)
  string(REPLACE "|" ";" eigen_dirs "${EIGEN_INCLUDE_DIRS}")
  foreach(dir IN LISTS eigen_dirs)
    list(APPEND eigen_flags "-I${dir}")
  endforeach()
  execute_process(
    COMMAND "${COMPILER}" -std=c++17 -fsyntax-only "-I${INCLUDE_DIR}" ${eigen_flags}
            "-DSCETO_CRTP_PAYLOAD=${crtp}" "-DSCETO_CPX_DATA=${cpx}" "${SOURCE}"
    RESULT_VARIABLE result ERROR_VARIABLE output OUTPUT_VARIABLE output)
  set(${result_var} "${result}" PARENT_SCOPE)
  set(${output_var} "${output}" PARENT_SCOPE)
endfunction()

compile(30 98 result output)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "payloads at the limits do not compile:\n${output}")
endif()
# Both static_asserts fire in one compile: each names its own limit.
compile(31 99 result output)
if(result EQUAL 0 OR NOT output MATCHES "a CRTP payload holds at most 30 bytes"
   OR NOT output MATCHES "a CPX packet holds at most 98 bytes after its header")
  message(FATAL_ERROR "a 31-byte CRTP payload and 99 bytes of CPX data should fail their static_asserts:\n${output}")
endif()
message(STATUS "fixed-size payloads over the limits fail to compile, as they should")
