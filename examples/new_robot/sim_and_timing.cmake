# The simulated hit and the timing table of the example robot, from the installed package:
# ROBOT_TARGET is its library target (hitflux_add_robot), ROBOT_NAME its name (the namespace
# hitflux::robots::ROBOT_NAME). Adds the executable ${ROBOT_NAME}_sim_hit (linking hitflux::sim)
# and, through hitflux_add_timing_test, ${ROBOT_NAME}-timing-step and the target ${ROBOT_NAME}-timing.
foreach(v ROBOT_TARGET ROBOT_NAME)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "sim_and_timing.cmake: set ${v} before including it")
  endif()
endforeach()
if(NOT DEFINED ROBOT_HEADER)
  set(ROBOT_HEADER "hitflux/robots/${ROBOT_NAME}.hpp")
endif()
add_executable(${ROBOT_NAME}_sim_hit ${CMAKE_CURRENT_LIST_DIR}/sim_hit.cpp)
target_compile_definitions(${ROBOT_NAME}_sim_hit PRIVATE
  HITFLUX_EXAMPLE_ROBOT=::hitflux::robots::${ROBOT_NAME}::Robot
  HITFLUX_EXAMPLE_ROBOT_HEADER="${ROBOT_HEADER}")
target_link_libraries(${ROBOT_NAME}_sim_hit PRIVATE ${ROBOT_TARGET} hitflux::sim)
hitflux_add_timing_test(TARGET ${ROBOT_TARGET} NAME ${ROBOT_NAME} HEADER ${ROBOT_HEADER})
