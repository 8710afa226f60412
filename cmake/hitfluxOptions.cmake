# Every build option of hitflux, with what it needs.
#
# The core library and the generated models need Eigen only; the generator needs urdfdom. The other
# parts are on by default only when hitflux is the top-level project (not when a user project adds
# it with add_subdirectory or FetchContent). A part that is on by default but whose dependencies
# are missing is skipped with a STATUS line naming the package; a part asked for on the command
# line (-DHITFLUX_BUILD_X=ON) whose dependencies are missing stops the configuration with a message
# naming the option and the package.
#
#   option                    default              needs
#   HITFLUX_BUILD_CODEGEN     ON                   urdfdom, console_bridge, TinyXML
#   HITFLUX_BUILD_PORT        ON                   (Linux for the RT runner; Threads)
#   HITFLUX_BUILD_SIM         top-level            HITFLUX_BUILD_PORT, Linux, ODE (pkg-config), toml++
#   HITFLUX_BUILD_VIEWER      OFF                  HITFLUX_BUILD_SIM, npm (runs `npm ci`: network)
#   HITFLUX_BUILD_TESTS       top-level            doctest
#   HITFLUX_TEST_REFERENCES   top-level            HITFLUX_BUILD_TESTS, orocos-KDL, kdl_parser, NLopt
#   HITFLUX_BUILD_BENCHMARKS  top-level            HITFLUX_BUILD_TESTS, Google Benchmark, orocos-KDL
#   HITFLUX_WERROR            OFF                  (warnings as errors; the dev and ci presets)
#   HITFLUX_TARGET_CLONES     ON                   (AVX2 versions where the toolchain allows)
#   HITFLUX_SANITIZE          ""                   (e.g. address,undefined)
#   HITFLUX_FUZZ              OFF                  clang (libFuzzer)
#   HITFLUX_RT_NO_EXCEPTIONS  OFF                  HITFLUX_BUILD_CODEGEN=OFF, HITFLUX_BUILD_SIM=OFF
#   HITFLUX_WITH_FRI          AUTO                 KUKA's FRI client SDK (port/fri/part.cmake)

# hitflux_option(NAME "doc" DEFAULT): an option that remembers whether the user set it. A value
# given on the first configure (or on any later one, as -DNAME=...) counts as asked for.
macro(hitflux_option name doc default)
  if(DEFINED ${name} AND NOT DEFINED CACHE{_HITFLUX_DEFAULTED_${name}})
    set(_HITFLUX_ASKED_${name} ON)
  elseif(DEFINED CACHE{_HITFLUX_DEFAULTED_${name}} AND NOT "${${name}}" STREQUAL "$CACHE{_HITFLUX_DEFAULTED_${name}}")
    set(_HITFLUX_ASKED_${name} ON)
  else()
    set(_HITFLUX_ASKED_${name} OFF)
  endif()
  option(${name} "${doc}" ${default})
  if(NOT _HITFLUX_ASKED_${name})
    set(_HITFLUX_DEFAULTED_${name} "${${name}}" CACHE INTERNAL "default value of ${name}")
  else()
    unset(_HITFLUX_DEFAULTED_${name} CACHE)
  endif()
  # The value this configuration builds with (a part skipped for missing packages turns it off).
  set(HITFLUX_ENABLE_${name} ${${name}})
endmacro()

# hitflux_requirement_missing(OPTION "what is missing"): skip the part (on by default) or stop
# (asked for).
function(hitflux_requirement_missing name what)
  if(_HITFLUX_ASKED_${name})
    if(what MATCHES "^HITFLUX_")
      set(remedy "turn that on")
    else()
      set(remedy "install it")
    endif()
    message(FATAL_ERROR "hitflux: ${name}=ON needs ${what}; ${remedy}, or configure with "
                        "-D${name}=OFF")
  endif()
  if(what MATCHES "^HITFLUX_")
    message(STATUS "hitflux: ${name} off: it needs ${what}")
  else()
    message(STATUS "hitflux: ${name} off: ${what} not found (-D${name}=ON to require it)")
  endif()
  set(HITFLUX_ENABLE_${name} OFF PARENT_SCOPE)
  set(${name} OFF PARENT_SCOPE)
endfunction()

hitflux_option(HITFLUX_BUILD_CODEGEN "Build hitflux-codegen and check generated/ for drift (urdfdom)" ON)
hitflux_option(HITFLUX_BUILD_PORT "Build the port layer: robot-link emulator, RT runner, FRI adapter" ON)
hitflux_option(HITFLUX_BUILD_SIM "Build the simulator hitflux-sim and hitflux-plan (ODE, toml++)" ${PROJECT_IS_TOP_LEVEL})
hitflux_option(HITFLUX_BUILD_VIEWER "Vendor three.js for the replay viewer with npm ci (network)" OFF)
hitflux_option(HITFLUX_BUILD_TESTS "Build the doctest suite" ${PROJECT_IS_TOP_LEVEL})
hitflux_option(HITFLUX_TEST_REFERENCES "Build the tests against KDL and NLopt (test_model_kdl, test_manipulability)" ${PROJECT_IS_TOP_LEVEL})
hitflux_option(HITFLUX_BUILD_BENCHMARKS "Build the Google Benchmark programs in test/bench" ${PROJECT_IS_TOP_LEVEL})
option(HITFLUX_WERROR "Treat compiler warnings in hitflux's own code as errors" OFF)
option(HITFLUX_TARGET_CLONES "Multiversion the generated models for AVX2 where supported" ON)
set(HITFLUX_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined")
option(HITFLUX_FUZZ "Build test/fuzz as libFuzzer binaries (clang)" OFF)
option(HITFLUX_RT_NO_EXCEPTIONS "Build with -fno-exceptions -fno-rtti (needs CODEGEN and SIM OFF)" OFF)

# --- what each part needs -----------------------------------------------------------------------
if(HITFLUX_ENABLE_HITFLUX_BUILD_CODEGEN)
  find_package(urdfdom QUIET)
  find_package(console_bridge QUIET)
  find_path(HITFLUX_TINYXML_INCLUDE_DIR tinyxml.h)
  find_library(HITFLUX_TINYXML_LIBRARY tinyxml)
  if(NOT urdfdom_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_CODEGEN "urdfdom (Debian liburdfdom-dev)")
  elseif(NOT console_bridge_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_CODEGEN "console_bridge (Debian libconsole-bridge-dev)")
  elseif(NOT HITFLUX_TINYXML_INCLUDE_DIR OR NOT HITFLUX_TINYXML_LIBRARY)
    hitflux_requirement_missing(HITFLUX_BUILD_CODEGEN "TinyXML (Debian libtinyxml-dev)")
  endif()
endif()

if(HITFLUX_ENABLE_HITFLUX_BUILD_SIM)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(ODE QUIET IMPORTED_TARGET ode)
  endif()
  find_package(tomlplusplus QUIET)
  if(NOT HITFLUX_ENABLE_HITFLUX_BUILD_PORT)
    hitflux_requirement_missing(HITFLUX_BUILD_SIM
      "HITFLUX_BUILD_PORT=ON (the simulator drives the arm through the port layer's robot link)")
  elseif(NOT CMAKE_SYSTEM_NAME STREQUAL "Linux")
    hitflux_requirement_missing(HITFLUX_BUILD_SIM "Linux (the port layer's RT runner)")
  elseif(NOT ODE_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_SIM "the Open Dynamics Engine (pkg-config ode; Debian libode-dev)")
  elseif(NOT tomlplusplus_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_SIM "toml++ (find_package(tomlplusplus); Debian libtomlplusplus-dev)")
  endif()
endif()

if(HITFLUX_ENABLE_HITFLUX_BUILD_VIEWER)
  find_program(HITFLUX_NPM npm)
  if(NOT HITFLUX_ENABLE_HITFLUX_BUILD_SIM)
    hitflux_requirement_missing(HITFLUX_BUILD_VIEWER "HITFLUX_BUILD_SIM=ON (the viewer shows the simulator's replays)")
  elseif(NOT HITFLUX_NPM)
    hitflux_requirement_missing(HITFLUX_BUILD_VIEWER "npm (Debian npm)")
  endif()
endif()

if(HITFLUX_ENABLE_HITFLUX_BUILD_TESTS)
  find_package(doctest QUIET)
  if(NOT doctest_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_TESTS "doctest (Debian doctest-dev)")
  endif()
endif()

# orocos-KDL, kdl_parser (test/support/kdl.cmake finds them in detail) and NLopt.
set(_hitflux_references_missing "")
if(HITFLUX_ENABLE_HITFLUX_TEST_REFERENCES OR HITFLUX_ENABLE_HITFLUX_BUILD_BENCHMARKS)
  find_package(orocos_kdl CONFIG QUIET)
  find_path(HITFLUX_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
  find_path(HITFLUX_NLOPT_INCLUDE_DIR nlopt.hpp)
  find_library(HITFLUX_NLOPT_CXX_LIBRARY nlopt_cxx)
  if(NOT orocos_kdl_FOUND)
    set(_hitflux_references_missing "orocos-KDL (Debian liborocos-kdl-dev)")
  elseif(NOT HITFLUX_KDL_PARSER_INCLUDE_DIR)
    set(_hitflux_references_missing "kdl_parser (Debian libkdl-parser-dev)")
  endif()
endif()
if(HITFLUX_ENABLE_HITFLUX_TEST_REFERENCES)
  if(NOT HITFLUX_ENABLE_HITFLUX_BUILD_TESTS)
    hitflux_requirement_missing(HITFLUX_TEST_REFERENCES "HITFLUX_BUILD_TESTS=ON")
  elseif(_hitflux_references_missing)
    hitflux_requirement_missing(HITFLUX_TEST_REFERENCES "${_hitflux_references_missing}")
  elseif(NOT HITFLUX_NLOPT_INCLUDE_DIR OR NOT HITFLUX_NLOPT_CXX_LIBRARY)
    hitflux_requirement_missing(HITFLUX_TEST_REFERENCES "NLopt (Debian libnlopt-cxx-dev)")
  endif()
endif()
if(HITFLUX_ENABLE_HITFLUX_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(NOT HITFLUX_ENABLE_HITFLUX_BUILD_TESTS)
    hitflux_requirement_missing(HITFLUX_BUILD_BENCHMARKS "HITFLUX_BUILD_TESTS=ON")
  elseif(NOT benchmark_FOUND)
    hitflux_requirement_missing(HITFLUX_BUILD_BENCHMARKS "Google Benchmark (Debian libbenchmark-dev)")
  elseif(_hitflux_references_missing)
    hitflux_requirement_missing(HITFLUX_BUILD_BENCHMARKS "${_hitflux_references_missing}")
  endif()
endif()

if(HITFLUX_FUZZ AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "HITFLUX_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}")
endif()

message(STATUS "hitflux: building the library and models; generator ${HITFLUX_BUILD_CODEGEN}, "
               "port ${HITFLUX_BUILD_PORT}, simulator ${HITFLUX_BUILD_SIM}, viewer ${HITFLUX_BUILD_VIEWER}, "
               "tests ${HITFLUX_BUILD_TESTS} (references ${HITFLUX_TEST_REFERENCES}), "
               "benchmarks ${HITFLUX_BUILD_BENCHMARKS}, warnings as errors ${HITFLUX_WERROR}")
