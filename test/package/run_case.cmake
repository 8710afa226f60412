# cmake -DCASE=name -DPREFIX=dir -DURDF=file -DSCRATCH=dir -DSTAGE=configure|build|regenerate
#       [-DEXPECT=regex] [-DCXX_COMPILER=c++] -P run_case.cmake
# Configures (and for STAGE build, builds the generation step of) project/ for CASE against the
# hitflux installed in PREFIX, and checks that it fails with a message matching EXPECT; STAGE
# regenerate checks instead that a changed config file regenerates the model.
file(REMOVE_RECURSE "${SCRATCH}")
file(MAKE_DIRECTORY "${SCRATCH}")
set(config "${SCRATCH}/arm.codegen")
if(CASE STREQUAL "bad_config")
  file(WRITE "${config}" "name = arm\nbase = hoop7_base\ntool_xyzz = 0 0 0.04\n")
else()
  file(WRITE "${config}" "name = arm\nbase = hoop7_base\ntip = hoop7_flange\ntool_xyz = 0 0 0.04\n")
endif()
set(args -S "${CMAKE_CURRENT_LIST_DIR}/project" -B "${SCRATCH}/build" -DCASE=${CASE}
         -DURDF=${URDF} -DCONFIG=${config} -DHITFLUX_CMAKE_DIR=${PREFIX}/lib/cmake/hitflux)
if(CXX_COMPILER)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(CASE STREQUAL "wrong_processor")
  # This package in a cross build for aarch64, found through hitflux_DIR.
  list(APPEND args -DCMAKE_SYSTEM_NAME=Linux -DCMAKE_SYSTEM_PROCESSOR=aarch64
                   -Dhitflux_DIR=${PREFIX}/lib/cmake/hitflux)
elseif(CASE STREQUAL "cross_without_host_generator")
  list(APPEND args -DCMAKE_SYSTEM_NAME=Linux -DCMAKE_SYSTEM_PROCESSOR=aarch64)
else()
  list(APPEND args -DCMAKE_PREFIX_PATH=${PREFIX})
endif()

function(expect_failure what status output)
  if(status EQUAL 0)
    message(FATAL_ERROR "${CASE}: ${what} succeeded, expected a failure matching '${EXPECT}':\n${output}")
  endif()
  string(REGEX REPLACE "\n *" " " joined "${output}")
  if(NOT joined MATCHES "${EXPECT}")
    message(FATAL_ERROR "${CASE}: ${what} failed without the message '${EXPECT}':\n${output}")
  endif()
  message(STATUS "${CASE}: ${what} refused as expected")
endfunction()

execute_process(COMMAND ${CMAKE_COMMAND} ${args} RESULT_VARIABLE status
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(STAGE STREQUAL "configure")
  expect_failure("configuring" "${status}" "${out}${err}")
  return()
endif()
if(NOT status EQUAL 0)
  message(FATAL_ERROR "${CASE}: configuring failed:\n${out}${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${SCRATCH}/build" --target arm_codegen
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(STAGE STREQUAL "build")
  expect_failure("building" "${status}" "${out}${err}")
  return()
endif()

# regenerate: the tool offset of the config is in the generated banner; a new one regenerates.
set(header "${SCRATCH}/build/hitflux_robots/arm/include/hitflux/robots/arm.hpp")
if(NOT status EQUAL 0 OR NOT EXISTS "${header}")
  message(FATAL_ERROR "${CASE}: generating failed:\n${out}${err}")
endif()
file(READ "${header}" first)
file(WRITE "${config}" "name = arm\nbase = hoop7_base\ntip = hoop7_flange\ntool_xyz = 0 0 0.07\n")
execute_process(COMMAND ${CMAKE_COMMAND} --build "${SCRATCH}/build" --target arm_codegen
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
file(READ "${header}" second)
if(NOT status EQUAL 0 OR first STREQUAL second)
  message(FATAL_ERROR "${CASE}: changing the config did not regenerate ${header}:\n${out}${err}")
endif()
file(READ "${SCRATCH}/build/hitflux_robots/arm/include/hitflux/robots/arm.cpp" source)
if(NOT source MATCHES "xyz 0.0 0.0 0.07")
  message(FATAL_ERROR "${CASE}: the regenerated model does not carry the new tool offset")
endif()
message(STATUS "${CASE}: the config change regenerated the model")
