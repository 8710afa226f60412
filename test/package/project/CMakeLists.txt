# One user project per refusal of the installed package (CASE), configured by run_case.cmake.
cmake_minimum_required(VERSION 3.25)
project(hitflux_package_case LANGUAGES CXX)

if(CASE STREQUAL "cross_without_host_generator")
  # A cross build (CMAKE_SYSTEM_PROCESSOR=aarch64) with no host generator named: the function
  # alone, since find_package(hitflux) refuses this x86-64 package first (case wrong_processor).
  include(${HITFLUX_CMAKE_DIR}/hitfluxAddRobot.cmake)
  hitflux_add_robot(arm URDF ${URDF})
  return()
endif()

find_package(hitflux REQUIRED)
if(CASE STREQUAL "missing_urdf")
  hitflux_add_robot(arm URDF no_such_arm.urdf)
elseif(CASE STREQUAL "missing_config")
  hitflux_add_robot(arm URDF ${URDF} CONFIG no_such_arm.codegen)
elseif(CASE STREQUAL "short_tool_offset")
  hitflux_add_robot(arm URDF ${URDF} TOOL_XYZ 0 0.1)
elseif(CASE STREQUAL "bad_name")
  hitflux_add_robot(my-arm URDF ${URDF})
elseif(CASE STREQUAL "unknown_link")
  hitflux_add_robot(arm URDF ${URDF} BASE hoop7_base TIP no_such_link)
elseif(CASE STREQUAL "bad_config" OR CASE STREQUAL "regenerate")
  hitflux_add_robot(arm URDF ${URDF} CONFIG ${CONFIG})
else()
  message(FATAL_ERROR "unknown CASE '${CASE}'")
endif()
