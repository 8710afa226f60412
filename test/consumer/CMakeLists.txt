# A user project: find_package(hitflux) from an install prefix, link two robots.
cmake_minimum_required(VERSION 3.25)
project(hitflux_consumer LANGUAGES CXX)
find_package(hitflux 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hitflux::hitflux hitflux::iiwa7 hitflux::iiwa14_pybullet)
