# hitflux_add_timing_test(TARGET robot_target [NAME name] [HEADER header] [STATES n])
#
# For a generated robot's library target (hitflux_add_robot's NAME, or hitflux::NAME), builds
# NAME-timing-step, which runs HittingController<hitflux::robots::NAME::Robot>::step per state,
# and adds the target NAME-timing, which prints the instruction-count table of one controller step
# per mode (min, median, max, max/min over STATES states, default 1000, under callgrind) and the
# p50 / p99 wall times per mode. NAME defaults to the target's name without a "hitflux::" or
# "hitflux_" prefix; HEADER (what the tool includes for the robot) to hitflux/robots/NAME.hpp. Needs valgrind
# (its callgrind.h at build time, valgrind when NAME-timing runs).
include_guard(GLOBAL)

# The tool's sources: installed in share/hitflux/timing beside lib/cmake/hitflux, or in the
# source tree's test/bench beside cmake/.
if(EXISTS ${CMAKE_CURRENT_LIST_DIR}/../test/bench/robot_timing.cpp)
  set(HITFLUX_TIMING_SOURCE_DIR ${CMAKE_CURRENT_LIST_DIR}/../test/bench)
else()
  get_filename_component(HITFLUX_TIMING_SOURCE_DIR
                         ${CMAKE_CURRENT_LIST_DIR}/../../../share/hitflux/timing ABSOLUTE)
endif()

function(hitflux_add_timing_test)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "TARGET;NAME;HEADER;STATES" "")
  if(NOT arg_TARGET)
    message(FATAL_ERROR "hitflux_add_timing_test: TARGET robot_target is required")
  endif()
  if(NOT TARGET ${arg_TARGET})
    message(FATAL_ERROR "hitflux_add_timing_test: '${arg_TARGET}' is not a target")
  endif()
  if(NOT arg_NAME)
    string(REGEX REPLACE "^hitflux(::|_)" "" arg_NAME "${arg_TARGET}")
  endif()
  if(NOT arg_HEADER)
    set(arg_HEADER "hitflux/robots/${arg_NAME}.hpp")
  endif()
  if(NOT arg_STATES)
    set(arg_STATES 1000)
  endif()
  if(NOT EXISTS ${HITFLUX_TIMING_SOURCE_DIR}/robot_timing.cpp)
    message(FATAL_ERROR "hitflux_add_timing_test: ${HITFLUX_TIMING_SOURCE_DIR}/robot_timing.cpp "
                        "is missing")
  endif()
  find_path(HITFLUX_CALLGRIND_INCLUDE_DIR valgrind/callgrind.h)
  if(NOT HITFLUX_CALLGRIND_INCLUDE_DIR)
    message(FATAL_ERROR "hitflux_add_timing_test: valgrind/callgrind.h not found "
                        "(apt-get install valgrind)")
  endif()
  find_program(HITFLUX_VALGRIND valgrind)
  set(tool ${arg_NAME}-timing-step)
  add_executable(${tool} ${HITFLUX_TIMING_SOURCE_DIR}/robot_timing.cpp)
  target_include_directories(${tool} SYSTEM PRIVATE ${HITFLUX_CALLGRIND_INCLUDE_DIR})
  target_compile_definitions(${tool} PRIVATE
    HITFLUX_TIMING_ROBOT_HEADER="${arg_HEADER}"
    HITFLUX_TIMING_ROBOT=::hitflux::robots::${arg_NAME}::Robot)
  target_link_libraries(${tool} PRIVATE ${arg_TARGET})
  add_custom_target(${arg_NAME}-timing
    COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:${tool}> -DSTATES=${arg_STATES}
            -DVALGRIND=${HITFLUX_VALGRIND} -P ${HITFLUX_TIMING_SOURCE_DIR}/timing_table.cmake
    DEPENDS ${tool}
    COMMENT "${arg_NAME}: controller step timing over ${arg_STATES} states"
    USES_TERMINAL VERBATIM)
endfunction()
