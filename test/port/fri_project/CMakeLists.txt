# Builds port/fri (through its part.cmake) against an FRI client SDK
# (FRIClient_DIR), with the adapter unit test and the stop check, linking the
# libraries the calling build already built (HITFLUX_BUILT: a file setting
# their archives and include directories). Driven by run.cmake.
cmake_minimum_required(VERSION 3.25)
project(hitflux_fri_check LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT HITFLUX_SOURCE_DIR OR NOT HITFLUX_BUILT)
  message(FATAL_ERROR "set HITFLUX_SOURCE_DIR to the hitflux source tree and HITFLUX_BUILT to "
                      "the file naming its built libraries")
endif()
include(${HITFLUX_BUILT})
find_package(doctest REQUIRED)
find_package(Threads REQUIRED)

add_library(hitflux_warnings INTERFACE)
target_compile_options(hitflux_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
# The calling build's libraries, linked as they are.
add_library(hitflux STATIC IMPORTED)
set_target_properties(hitflux PROPERTIES IMPORTED_LOCATION "${HITFLUX_BUILT_CORE}"
                      INTERFACE_INCLUDE_DIRECTORIES "${HITFLUX_BUILT_INCLUDES}"
                      INTERFACE_COMPILE_DEFINITIONS "${HITFLUX_BUILT_DEFINITIONS}")
add_library(hitflux_iiwa7 STATIC IMPORTED)
set_target_properties(hitflux_iiwa7 PROPERTIES IMPORTED_LOCATION "${HITFLUX_BUILT_IIWA7}"
                      INTERFACE_LINK_LIBRARIES hitflux)
add_library(hitflux_port INTERFACE)
target_link_libraries(hitflux_port INTERFACE hitflux)
add_library(hitflux_port_rt STATIC IMPORTED)
set_target_properties(hitflux_port_rt PROPERTIES IMPORTED_LOCATION "${HITFLUX_BUILT_PORT_RT}"
                      INTERFACE_LINK_LIBRARIES "hitflux_port;Threads::Threads")

include(${HITFLUX_SOURCE_DIR}/port/fri/part.cmake)
if(NOT TARGET hitflux_port_fri)
  message(FATAL_ERROR "port/fri/part.cmake did not define hitflux_port_fri")
endif()

# The adapter test; with the fake SDK its robot-side seam, for another SDK the
# seam sources it names (HITFLUX_FRI_TEST_ROBOT_SOURCES), else none.
set(test_dir ${HITFLUX_SOURCE_DIR}/test/port)
if(FRIClient_FAKE)
  set(HITFLUX_FRI_TEST_ROBOT_SOURCES ${test_dir}/fake_fri/fri_test_robot_fake.cpp)
endif()
add_executable(test_fri_adapter ${test_dir}/test_fri_adapter.cpp ${HITFLUX_SOURCE_DIR}/test/main.cpp
               ${HITFLUX_FRI_TEST_ROBOT_SOURCES})
target_include_directories(test_fri_adapter PRIVATE ${test_dir})
if(HITFLUX_FRI_TEST_ROBOT_SOURCES)
  target_compile_definitions(test_fri_adapter PRIVATE HITFLUX_FRI_TEST_ROBOT=1)
endif()
target_link_libraries(test_fri_adapter PRIVATE hitflux_port_fri hitflux_port_rt doctest::doctest
                      Threads::Threads hitflux_warnings)

add_executable(hitflux-fri-stop-check ${CMAKE_CURRENT_LIST_DIR}/stop_check.cpp)
target_link_libraries(hitflux-fri-stop-check PRIVATE hitflux_warnings)
