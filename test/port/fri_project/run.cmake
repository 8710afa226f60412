# cmake -DSOURCE_DIR=<hitflux> -DFAKE_DIR=<SDK: dir of FRIClientConfig.cmake> -DMAJOR=<1|2>
#       -DSCRATCH=<dir> -DBUILT=<file naming the built libraries> [-DCXX=<compiler>]
#       [-DBUILD_TYPE=<type>] [-DSANITIZE=<list>] [-DEXPECT_CONFIGURE_FAILURE=ON] -P run.cmake
# Configures and builds fri_project against FAKE_DIR, runs the adapter test,
# hitflux-fri-client's argument checks, its bounded runs with no robot
# (--cycles, --duration) and the stop check.
# With EXPECT_CONFIGURE_FAILURE, checks instead that HITFLUX_WITH_FRI=ON
# without an SDK fails at configure time with a clear message.
set(build "${SCRATCH}/build")
if(NOT BUILD_TYPE)
  set(BUILD_TYPE Release)
endif()
set(args -S "${CMAKE_CURRENT_LIST_DIR}" -B "${build}" -DCMAKE_BUILD_TYPE=${BUILD_TYPE}
         -DHITFLUX_SOURCE_DIR=${SOURCE_DIR} -DHITFLUX_BUILT=${BUILT} -DHITFLUX_WITH_FRI=ON
         -DFRIClient_DIR=${FAKE_DIR})
if(DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  list(APPEND args -DCMAKE_CXX_COMPILER_LAUNCHER=$ENV{CMAKE_CXX_COMPILER_LAUNCHER})
endif()
if(TOOLCHAIN)
  list(APPEND args --toolchain ${TOOLCHAIN})
elseif(CXX)
  list(APPEND args -DCMAKE_CXX_COMPILER=${CXX})
endif()
# SANITIZE: the sanitizer list of the calling build (.ci/sanitize), applied here too.
if(SANITIZE)
  list(APPEND args "-DCMAKE_CXX_FLAGS=-fsanitize=${SANITIZE} -fno-sanitize-recover=all"
                   -DCMAKE_EXE_LINKER_FLAGS=-fsanitize=${SANITIZE})
endif()
# EMULATOR: a ;-list (e.g. qemu-aarch64;-L;/usr/aarch64-linux-gnu) the programs run under.
set(run ${EMULATOR})

if(EXPECT_CONFIGURE_FAILURE)
  file(REMOVE_RECURSE "${SCRATCH}")
  execute_process(COMMAND ${CMAKE_COMMAND} ${args} RESULT_VARIABLE r OUTPUT_VARIABLE out
                  ERROR_VARIABLE err)
  if(r EQUAL 0)
    message(FATAL_ERROR "HITFLUX_WITH_FRI=ON configured without an SDK at ${FAKE_DIR}")
  endif()
  string(FIND "${err}" "HITFLUX_WITH_FRI=ON but KUKA's FRI client SDK was not found" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "configure failed without the expected message:\n${err}")
  endif()
  return()
endif()

execute_process(COMMAND ${CMAKE_COMMAND} ${args} RESULT_VARIABLE r OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "configuring against ${FAKE_DIR} failed:\n${out}\n${err}")
endif()
string(FIND "${out}" "FRI adapter built against FRI client SDK ${MAJOR}." at)
if(at EQUAL -1)
  message(FATAL_ERROR "configure did not report FRI client SDK ${MAJOR}.x:\n${out}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build "${build}" -j2 RESULT_VARIABLE r
                OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT r EQUAL 0)
  message(FATAL_ERROR "building against ${FAKE_DIR} failed:\n${out}\n${err}")
endif()
execute_process(COMMAND ${run} "${build}/test_fri_adapter" RESULT_VARIABLE r OUTPUT_VARIABLE out
                ERROR_VARIABLE err)
message("${out}${err}")
if(NOT r EQUAL 0)
  message(FATAL_ERROR "test_fri_adapter failed against ${FAKE_DIR}")
endif()

# Each SDK version's test has its own UDP ports, so that the tests of both run side by side.
math(EXPR client_port "30400 + 2 * ${MAJOR}")
math(EXPR stop_port "30401 + 2 * ${MAJOR}")

# No robot sends: --cycles counts receive rounds (here 5 ms slices), --duration seconds.
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port ${client_port} --cycles 10
                        --receive-timeout 5
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
string(FIND "${out}" "FRI client SDK ${MAJOR}." at_version)
string(FIND "${out}" "10 receive rounds (10 without a message" at_rounds)
if(NOT r EQUAL 0 OR at_version EQUAL -1 OR at_rounds EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client --cycles 10 with no robot: exit ${r}\n${out}\n${err}")
endif()
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port ${client_port} --duration 0.3
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
string(FIND "${out}" "0 callbacks" at_end)
if(NOT r EQUAL 0 OR at_end EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client --duration 0.3 with no robot: exit ${r}\n${out}\n${err}")
endif()
# SIGTERM and SIGINT with no robot sending: exit 0 within 100 ms (native builds: the check
# forks the client itself).
if(EMULATOR)
  message("stop check skipped: the programs run under ${EMULATOR}")
else()
  # Under AddressSanitizer the exit-time leak check adds tens of ms to the exit: off for this
  # timing only (the client's other runs here check for leaks).
  set(stop_env)
  if(SANITIZE)
    set(stop_env ${CMAKE_COMMAND} -E env "ASAN_OPTIONS=$ENV{ASAN_OPTIONS}:detect_leaks=0")
  endif()
  execute_process(COMMAND ${stop_env} "${build}/hitflux-fri-stop-check" "${build}/hitflux-fri-client"
                          --port ${stop_port}
                  RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 120)
  message("${out}${err}")
  if(NOT r EQUAL 0)
    message(FATAL_ERROR "stop check failed: exit ${r}\n${out}\n${err}")
  endif()
endif()
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port 0
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "--port = 0" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client --port 0: exit ${r}\n${out}\n${err}")
endif()
# The hitting handler's configuration: a bad key or value is named, before any connection.
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port ${client_port} --handler-config "flux=0.6,hit_pont=1:2:3"
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "unknown key 'hit_pont'" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client with a bad handler key: exit ${r}\n${out}\n${err}")
endif()
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port ${client_port} --handler-config "hit_point=5:0:0"
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "hit_point = 5: |x*| (the value, m) is outside the reachable sphere" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client with an unreachable hit point: exit ${r}\n${out}\n${err}")
endif()
