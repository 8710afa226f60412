# cmake -DSOURCE_DIR=<hitflux> -DFAKE_DIR=<fake SDK variant> -DMAJOR=<1|2> -DSCRATCH=<dir>
#       [-DCXX=<compiler>] [-DSANITIZE=<list>] [-DEXPECT_CONFIGURE_FAILURE=ON] -P run.cmake
# Configures and builds fri_project against FAKE_DIR, runs the adapter test
# and hitflux-fri-client (which cannot connect with the fake UdpConnection).
# With EXPECT_CONFIGURE_FAILURE, checks instead that HITFLUX_WITH_FRI=ON
# without an SDK fails at configure time with a clear message.
set(build "${SCRATCH}/build")
set(args -S "${CMAKE_CURRENT_LIST_DIR}" -B "${build}" -DCMAKE_BUILD_TYPE=Release
         -DHITFLUX_SOURCE_DIR=${SOURCE_DIR} -DHITFLUX_WITH_FRI=ON -DFRIClient_DIR=${FAKE_DIR})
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
string(FIND "${out}" "FRI adapter built against FRIClient ${MAJOR}." at)
if(at EQUAL -1)
  message(FATAL_ERROR "configure did not report FRIClient ${MAJOR}.x:\n${out}")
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

execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port 30299 --cycles 1
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${out}" "FRI client SDK ${MAJOR}." at_version)
string(FIND "${err}" "cannot open the FRI connection on port 30299" at_error)
if(NOT r EQUAL 1 OR at_version EQUAL -1 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client with the fake connection: exit ${r}\n${out}\n${err}")
endif()
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port 0
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "--port = 0" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client --port 0: exit ${r}\n${out}\n${err}")
endif()
# The hitting handler's configuration: a bad key or value is named, before any connection.
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port 30299 --handler-config "flux=0.6,hit_pont=1:2:3"
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "unknown key 'hit_pont'" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client with a bad handler key: exit ${r}\n${out}\n${err}")
endif()
execute_process(COMMAND ${run} "${build}/hitflux-fri-client" --port 30299 --handler-config "hit_point=5:0:0"
                RESULT_VARIABLE r OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "hit_point = 5: |x*| (the value, m) is outside the reachable sphere" at_error)
if(NOT r EQUAL 2 OR at_error EQUAL -1)
  message(FATAL_ERROR "hitflux-fri-client with an unreachable hit point: exit ${r}\n${out}\n${err}")
endif()
