# The hoop7 arm of examples/new_robot on the real-time port layer: the hitting controller in the
# controller cycle with its safety guard, against the robot-link emulator over the virtual link.
# Native:
#   cmake -S examples/rt_box -B build-rt-box -DCMAKE_PREFIX_PATH=/path/to/hitflux/prefix
# For the aarch64 RT box, against an aarch64 install of hitflux, with a host install's generator
# (the test runs under qemu-aarch64 through the toolchain's CMAKE_CROSSCOMPILING_EMULATOR):
#   cmake -S examples/rt_box -B build-rt-box-aarch64 \
#     --toolchain /path/to/aarch64/prefix/share/hitflux/toolchains/aarch64-linux-gnu.cmake \
#     -DHITFLUX_AARCH64_PREFIX=/path/to/aarch64/prefix -DCMAKE_PREFIX_PATH=/path/to/aarch64/prefix \
#     -DHITFLUX_HOST_PREFIX=/path/to/host/prefix
#   cmake --build build-rt-box-aarch64 && ctest --test-dir build-rt-box-aarch64
cmake_minimum_required(VERSION 3.25)
project(hitflux_rt_box LANGUAGES CXX)
find_package(hitflux 0.1 REQUIRED)

set(HOOP7_DIR ${CMAKE_CURRENT_SOURCE_DIR}/../new_robot)
hitflux_add_robot(hoop7 URDF ${HOOP7_DIR}/hoop7.urdf CONFIG ${HOOP7_DIR}/hoop7_tool.codegen)

add_executable(hoop7_rt_box hoop7_rt_box.cpp)
target_link_libraries(hoop7_rt_box PRIVATE hoop7 hitflux::port hitflux::port_testing)
target_include_directories(hoop7_rt_box PRIVATE ${HOOP7_DIR})  # hoop7_hit_config.hpp, the same hit

enable_testing()
add_test(NAME hoop7_rt_box COMMAND hoop7_rt_box)
