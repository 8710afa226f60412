cmake_minimum_required(VERSION 3.25)
project(hitflux VERSION 0.1.0 DESCRIPTION "Impact-aware hitting control for redundant arms"
        LANGUAGES CXX)

# The controller library and the generated models need Eigen only, so they
# cross-compile alone (HITFLUX_BUILD_CODEGEN=OFF, HITFLUX_BUILD_TESTS as wanted).
option(HITFLUX_BUILD_CODEGEN "Build hitflux-codegen and check generated/ for drift (urdfdom)" ON)
option(HITFLUX_BUILD_TESTS "Build the doctest suite and the benchmarks" ON)
option(HITFLUX_BUILD_BENCHMARKS "Build the Google Benchmark programs in test/bench" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(HITFLUX_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# --- hardening builds (.ci/sanitize, .ci/fuzz) --------------------------------
# HITFLUX_SANITIZE instruments every target of this build, e.g. "address,undefined"; a
# sanitizer report aborts the program. HITFLUX_FUZZ (clang only) builds the targets of test/fuzz
# as libFuzzer binaries; libFuzzer's coverage instrumentation goes into the code they reach
# (their own translation units, where the header-only library is instantiated, and the URDF
# front end), not into the tests, which it would slow down severalfold.
set(HITFLUX_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(HITFLUX_FUZZ "Build test/fuzz as libFuzzer binaries (clang)" OFF)
if(HITFLUX_SANITIZE)
  add_compile_options(-fsanitize=${HITFLUX_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${HITFLUX_SANITIZE})
endif()
if(HITFLUX_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HITFLUX_FUZZ needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()

# Warnings as errors on our own code only (never exported to users).
add_library(hitflux_warnings INTERFACE)
target_compile_options(hitflux_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror
  # GCC 12 reports std::string concatenation at -O2 as overlapping memcpy
  # (false positive, GCC bug 105329, fixed in GCC 13).
  $<$<AND:$<CXX_COMPILER_ID:GNU>,$<VERSION_LESS:$<CXX_COMPILER_VERSION>,13>>:-Wno-restrict>)

# --- core library (include/hitflux, src) ------------------------------------
add_library(hitflux STATIC src/version.cpp)
add_library(hitflux::hitflux ALIAS hitflux)
target_compile_features(hitflux PUBLIC cxx_std_20)
target_include_directories(hitflux PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(hitflux PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:hitflux_warnings>)

# --- generated robot models (generated/<robot>) -----------------------------
# Function multiversioning of the generated code (hitflux/generated_code.hpp):
# on x86-64 toolchains with ifunc support each generated function is also
# compiled for AVX2, and the loader picks the version per process. The results
# are bitwise the same either way; no -march flag is involved, so binaries run
# on any x86-64 and cross-compiles (e.g. ARM) get plain functions.
option(HITFLUX_TARGET_CLONES "Multiversion the generated models for AVX2 where supported" ON)
set(HITFLUX_HAVE_TARGET_CLONES OFF)
if(HITFLUX_TARGET_CLONES)
  include(CheckCXXSourceCompiles)
  check_cxx_source_compiles([=[
    #if !defined(__x86_64__)
    #error not x86-64
    #endif
    __attribute__((target_clones("avx2", "default"))) int twice(int x) { return 2 * x; }
    __attribute__((target("default"))) int once(int x) { return x; }
    __attribute__((target("avx2"))) int once(int x) { return x; }
    int main(int argc, char**) { return twice(argc) - once(2 * argc); }
  ]=] HITFLUX_TOOLCHAIN_HAS_TARGET_CLONES)
  # (GCC only: see include/hitflux/generated_code.hpp for clang.)
  if(HITFLUX_TOOLCHAIN_HAS_TARGET_CLONES AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    set(HITFLUX_HAVE_TARGET_CLONES ON)
  endif()
endif()
message(STATUS "hitflux: AVX2 versions of the generated models: ${HITFLUX_HAVE_TARGET_CLONES}")

set(HITFLUX_ROBOTS iiwa7 iiwa14_pybullet testarm6)
foreach(robot IN LISTS HITFLUX_ROBOTS)
  add_library(hitflux_${robot} STATIC generated/${robot}/${robot}.cpp)
  add_library(hitflux::${robot} ALIAS hitflux_${robot})
  set_target_properties(hitflux_${robot} PROPERTIES EXPORT_NAME ${robot})
  # <hitflux/robots/${robot}.hpp>; the robots' own folder too while sources still
  # include the header by its bare name.
  target_include_directories(hitflux_${robot} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/generated/${robot}>
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/generated/${robot}/hitflux/robots>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/hitflux/robots>)
  target_link_libraries(hitflux_${robot} PUBLIC hitflux PRIVATE $<BUILD_INTERFACE:hitflux_warnings>)
  if(HITFLUX_HAVE_TARGET_CLONES)
    target_compile_definitions(hitflux_${robot} PRIVATE HITFLUX_TARGET_CLONES)
  endif()
  install(FILES generated/${robot}/hitflux/robots/${robot}.hpp
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hitflux/robots)
endforeach()

# --- generator and drift check ----------------------------------------------
if(HITFLUX_BUILD_CODEGEN)
  add_subdirectory(codegen)
endif()

# --- real-time ports (port/) -------------------------------------------------
option(HITFLUX_BUILD_PORT "Build the port layer: robot-link emulator, RT runner, FRI adapter" ON)
if(HITFLUX_BUILD_PORT)
  add_subdirectory(port)
endif()

# --- main job -----------------------------------------------------------------
option(HITFLUX_BUILD_SIM "Build hitflux-sim (the main job)" ON)
if(HITFLUX_BUILD_SIM)
  add_subdirectory(sim)
endif()

# --- install / export: find_package(hitflux) --------------------------------
install(TARGETS hitflux EXPORT hitfluxTargets)
foreach(robot IN LISTS HITFLUX_ROBOTS)
  install(TARGETS hitflux_${robot} EXPORT hitfluxTargets)
endforeach()
install(DIRECTORY include/hitflux DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT hitfluxTargets NAMESPACE hitflux:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitflux)
configure_package_config_file(src/hitfluxConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitflux)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/hitflux)

# --- tests and benchmarks ---------------------------------------------------
if(HITFLUX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
