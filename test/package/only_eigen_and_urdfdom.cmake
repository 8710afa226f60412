# cmake -DSOURCE_DIR=<hitflux> -DSCRATCH=<dir> -DCASE=plain|tests_asked [-DCXX_COMPILER=c++]
#       -P only_eigen_and_urdfdom.cmake
# Configures hitflux as a top-level project with every optional package hidden (doctest,
# orocos-KDL, kdl_parser, NLopt, Google Benchmark, toml++, ODE through pkg-config, KUKA's FRI
# SDK), so that only Eigen and urdfdom (with console_bridge and TinyXML) are found, as on a
# machine where only those are installed.
#   plain: `cmake -S . -B b` configures, skips each part that needs a hidden package with a line
#          naming it, and leaves the library, the models, the generator and the port to build.
#   tests_asked: -DHITFLUX_BUILD_TESTS=ON stops the configuration, naming the option and doctest.
file(REMOVE_RECURSE "${SCRATCH}")
set(ENV{PKG_CONFIG_LIBDIR} "${SCRATCH}/no-pkg-config")
set(args -S "${SOURCE_DIR}" -B "${SCRATCH}/build")
foreach(package doctest orocos_kdl benchmark tomlplusplus FRIClient)
  list(APPEND args -DCMAKE_DISABLE_FIND_PACKAGE_${package}=ON)
endforeach()
list(APPEND args -DHITFLUX_NLOPT_INCLUDE_DIR=HITFLUX_NLOPT_INCLUDE_DIR-NOTFOUND
                 -DHITFLUX_KDL_PARSER_INCLUDE_DIR=HITFLUX_KDL_PARSER_INCLUDE_DIR-NOTFOUND)
if(CXX_COMPILER)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX_COMPILER})
endif()
if(CASE STREQUAL "tests_asked")
  list(APPEND args -DHITFLUX_BUILD_TESTS=ON)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} ${args} RESULT_VARIABLE status OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
string(REGEX REPLACE "\n *" " " joined "${out}${err}")

function(expect pattern)
  string(REGEX MATCH "${pattern}" found "${joined}")
  if(NOT found)
    message(FATAL_ERROR "${CASE}: the configure output lacks '${pattern}':\n${out}${err}")
  endif()
endfunction()

if(CASE STREQUAL "tests_asked")
  if(status EQUAL 0)
    message(FATAL_ERROR "tests_asked: configured with HITFLUX_BUILD_TESTS=ON and no doctest")
  endif()
  expect("hitflux: HITFLUX_BUILD_TESTS=ON needs doctest \\(Debian doctest-dev\\); install it, or configure with -DHITFLUX_BUILD_TESTS=OFF")
  message(STATUS "tests_asked: refused, naming the option and doctest")
  return()
endif()

if(NOT status EQUAL 0)
  message(FATAL_ERROR "plain: the configuration failed:\n${out}${err}")
endif()
expect("HITFLUX_BUILD_SIM off: the Open Dynamics Engine \\(pkg-config ode; Debian libode-dev\\) not found")
expect("HITFLUX_BUILD_TESTS off: doctest \\(Debian doctest-dev\\) not found")
expect("generator ON, port ON, simulator OFF, viewer OFF, tests OFF \\(references OFF\\), benchmarks OFF, warnings as errors OFF")
# The build would make the library, the models and the generator (and check generated/ for drift).
execute_process(COMMAND ${CMAKE_COMMAND} --build "${SCRATCH}/build" --target help
                RESULT_VARIABLE status OUTPUT_VARIABLE targets)
foreach(target hitflux hitflux_iiwa7 hitflux-codegen hitflux_drift_iiwa7 hitflux_port_rt)
  string(REGEX MATCH "\\.\\.\\. ${target}\n" found "${targets}")
  if(NOT found)
    message(FATAL_ERROR "plain: no target ${target} in the build:\n${targets}")
  endif()
endforeach()
foreach(target hitflux-sim test_model)
  string(REGEX MATCH "\\.\\.\\. ${target}\n" found "${targets}")
  if(found)
    message(FATAL_ERROR "plain: target ${target} configured although its packages are hidden")
  endif()
endforeach()
message(STATUS "plain: configured the library, the models, the generator and the port only")
