cmake_minimum_required(VERSION 3.25)
project(hitflux VERSION 0.1.0 DESCRIPTION "Impact-aware hitting control for redundant arms"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(HITFLUX_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# The controller library and the generated models need Eigen only, so they cross-compile alone.
# Every option, its default and what it needs: cmake/hitfluxOptions.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/hitfluxOptions.cmake)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# --- hardening builds (.ci/sanitize, .ci/fuzz) --------------------------------
# HITFLUX_SANITIZE instruments every target of this build, e.g. "address,undefined"; a
# sanitizer report aborts the program. HITFLUX_FUZZ (clang only) builds the targets of test/fuzz
# as libFuzzer binaries; libFuzzer's coverage instrumentation goes into the code they reach
# (their own translation units, where the header-only library is instantiated, and the URDF
# front end), not into the tests, which it would slow down severalfold.
if(HITFLUX_SANITIZE)
  add_compile_options(-fsanitize=${HITFLUX_SANITIZE} -fno-sanitize-recover=all
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${HITFLUX_SANITIZE})
endif()

# --- real-time build without exceptions and RTTI (.ci/cross-aarch64) ----------
# HITFLUX_RT_NO_EXCEPTIONS compiles every target with -fno-exceptions -fno-rtti: the core, the
# generated models, the port layer and their tests. Set-up code then reports a refusal on
# stderr and aborts (hitflux/setup_error.hpp); the real-time path never throws. doctest runs
# with all its assertions; its exception assertions (CHECK_THROWS...) compile to nothing there.
# The targets below keep exceptions and RTTI, because catching is what they do: the command-line
# programs (argument errors, the FRI SDK's own exceptions), and the tests whose cases check that
# set-up code refuses by throwing, or that catch a refusal to go on (fuzz_controller: the guard).
# The generator and the simulator parse files and report by exception: configure them OFF.
if(HITFLUX_RT_NO_EXCEPTIONS)
  if(HITFLUX_BUILD_CODEGEN OR HITFLUX_BUILD_SIM)
    message(FATAL_ERROR "HITFLUX_RT_NO_EXCEPTIONS needs HITFLUX_BUILD_CODEGEN=OFF and HITFLUX_BUILD_SIM=OFF")
  endif()
  add_compile_options(-fno-exceptions -fno-rtti -DDOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
  add_compile_definitions(HITFLUX_RT_NO_EXCEPTIONS_BUILD)
  set(HITFLUX_TARGETS_WITH_EXCEPTIONS
    hitflux-robot-emulator hitflux-mirror-client hitflux-rt-selftest hitflux-fri-client
    hitflux_port_fri test_fri_adapter test_feasibility test_hit_plan test_placement
    test_calibration_nlopt test_manipulability test_model_kdl test_emulator test_emulator_udp
    test_rt_runner test_port_guard fuzz_controller
    hitflux_test_main)  # doctest's runner, shared by both kinds of test
  function(hitflux_keep_exceptions)
    foreach(target IN LISTS HITFLUX_TARGETS_WITH_EXCEPTIONS)
      if(TARGET ${target})
        target_compile_options(${target} PRIVATE -fexceptions -frtti
                               -UDOCTEST_CONFIG_NO_EXCEPTIONS_BUT_WITH_ALL_ASSERTS)
      endif()
    endforeach()
  endfunction()
  cmake_language(DEFER DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} CALL hitflux_keep_exceptions)
endif()

# Warnings on our own code only (never exported to users); errors with HITFLUX_WERROR.
add_library(hitflux_warnings INTERFACE)
target_compile_options(hitflux_warnings INTERFACE -Wall -Wextra -Wpedantic
  $<$<BOOL:${HITFLUX_WERROR}>:-Werror>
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
# on any x86-64 and cross-compiles (e.g. ARM) get plain functions. The check
# (hitflux_check_target_clones) is the one hitflux_add_robot applies in user projects.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/hitfluxAddRobot.cmake)
set(HITFLUX_HAVE_TARGET_CLONES OFF)
if(HITFLUX_TARGET_CLONES)
  hitflux_check_target_clones(HITFLUX_HAVE_TARGET_CLONES)
endif()
message(STATUS "hitflux: AVX2 versions of the generated models: ${HITFLUX_HAVE_TARGET_CLONES}")
set_property(GLOBAL PROPERTY HITFLUX_HAVE_TARGET_CLONES ${HITFLUX_HAVE_TARGET_CLONES})

# Each robot's header is <hitflux/robots/NAME.hpp>: generated/NAME/hitflux/robots/NAME.hpp in the
# source tree, include/hitflux/robots/NAME.hpp installed.
set(HITFLUX_ROBOTS iiwa7 iiwa14_pybullet testarm6)
foreach(robot IN LISTS HITFLUX_ROBOTS)
  set(robot_dir ${CMAKE_CURRENT_SOURCE_DIR}/generated/${robot})
  set(robot_header ${robot_dir}/hitflux/robots/${robot}.hpp)
  add_library(hitflux_${robot} STATIC ${robot_dir}/${robot}.cpp)
  add_library(hitflux::${robot} ALIAS hitflux_${robot})
  set_target_properties(hitflux_${robot} PROPERTIES EXPORT_NAME ${robot})
  target_include_directories(hitflux_${robot} PUBLIC
    $<BUILD_INTERFACE:${robot_dir}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(hitflux_${robot} PUBLIC hitflux PRIVATE $<BUILD_INTERFACE:hitflux_warnings>)
  if(HITFLUX_HAVE_TARGET_CLONES)
    target_compile_definitions(hitflux_${robot} PRIVATE HITFLUX_TARGET_CLONES)
  endif()
  install(FILES ${robot_header} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/hitflux/robots)
endforeach()

# --- generator and drift check ----------------------------------------------
if(HITFLUX_BUILD_CODEGEN)
  add_subdirectory(codegen)
endif()

# --- real-time ports (port/) -------------------------------------------------
if(HITFLUX_BUILD_PORT)
  add_subdirectory(port)
endif()

# --- the simulator, the planner and the replay viewer (sim/) -----------------
if(HITFLUX_BUILD_SIM)
  add_subdirectory(sim)
endif()

# --- install / export: find_package(hitflux) --------------------------------
install(TARGETS hitflux EXPORT hitfluxTargets)
foreach(robot IN LISTS HITFLUX_ROBOTS)
  install(TARGETS hitflux_${robot} EXPORT hitfluxTargets)
endforeach()
install(DIRECTORY include/hitflux DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
set(HITFLUX_CMAKE_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/hitflux)
install(EXPORT hitfluxTargets NAMESPACE hitflux:: DESTINATION ${HITFLUX_CMAKE_INSTALL_DIR})
# The configuration the package was built for, which the config file compares with the
# consumer's (an aarch64 package in an x86-64 build is refused, and the reverse).
set(HITFLUX_PACKAGE_SYSTEM_NAME ${CMAKE_SYSTEM_NAME})
set(HITFLUX_PACKAGE_SYSTEM_PROCESSOR ${CMAKE_SYSTEM_PROCESSOR})
set(HITFLUX_PACKAGE_SIZEOF_VOID_P ${CMAKE_SIZEOF_VOID_P})
set(HITFLUX_PACKAGE_TARGET_CLONES ${HITFLUX_HAVE_TARGET_CLONES})
configure_package_config_file(src/hitfluxConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfig.cmake
  INSTALL_DESTINATION ${HITFLUX_CMAKE_INSTALL_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/hitfluxConfigVersion.cmake
              cmake/hitfluxAddRobot.cmake cmake/hitfluxRunCodegen.cmake
        DESTINATION ${HITFLUX_CMAKE_INSTALL_DIR})
# The cross toolchain of the RT box, for user projects (docs/new-robot.md).
install(FILES port/toolchains/aarch64-linux-gnu.cmake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/toolchains)
install(FILES port/toolchains/header-only/doctestConfig.cmake
        DESTINATION ${CMAKE_INSTALL_DATADIR}/hitflux/toolchains/header-only)

# --- tests and benchmarks ---------------------------------------------------
if(HITFLUX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
