# Builds port/rt and port/fri (through their part.cmake files) against a fake
# FRI client SDK (FRIClient_DIR), with the adapter unit test. Driven by run.cmake.
cmake_minimum_required(VERSION 3.25)
project(hitflux_fri_check LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT HITFLUX_SOURCE_DIR)
  message(FATAL_ERROR "set HITFLUX_SOURCE_DIR to the hitflux source tree")
endif()
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(doctest REQUIRED)

# The few targets of the main tree the two parts need (the port headers use
# only the core library's headers).
add_library(hitflux_warnings INTERFACE)
target_compile_options(hitflux_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
add_library(hitflux INTERFACE)
target_include_directories(hitflux INTERFACE ${HITFLUX_SOURCE_DIR}/include)
target_link_libraries(hitflux INTERFACE Eigen3::Eigen)
add_library(hitflux_port INTERFACE)
target_include_directories(hitflux_port INTERFACE ${HITFLUX_SOURCE_DIR}/port/include)
target_link_libraries(hitflux_port INTERFACE hitflux)

# The iiwa 7 model, for the program's hitting handler.
add_library(hitflux_iiwa7 STATIC ${HITFLUX_SOURCE_DIR}/generated/iiwa7/iiwa7.cpp)
target_include_directories(hitflux_iiwa7 PUBLIC ${HITFLUX_SOURCE_DIR}/generated/iiwa7)
target_link_libraries(hitflux_iiwa7 PUBLIC hitflux)

include(${HITFLUX_SOURCE_DIR}/port/rt/part.cmake)
include(${HITFLUX_SOURCE_DIR}/port/fri/part.cmake)
if(NOT TARGET hitflux_port_fri)
  message(FATAL_ERROR "port/fri/part.cmake did not define hitflux_port_fri")
endif()

add_executable(test_fri_adapter ${HITFLUX_SOURCE_DIR}/test/port/test_fri_adapter.cpp
               ${HITFLUX_SOURCE_DIR}/test/main.cpp)
target_link_libraries(test_fri_adapter PRIVATE hitflux_port_fri hitflux_port_rt doctest::doctest
                      hitflux_warnings)
