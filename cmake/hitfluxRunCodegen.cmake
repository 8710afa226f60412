# cmake -DREQUEST=codegen_request.cmake -P hitfluxRunCodegen.cmake (the build step of
# hitflux_add_robot): runs the generator into a scratch directory and moves NAME.hpp and NAME.cpp
# to include/hitflux/robots/, wherever in its output directory the generator put them.
include("${REQUEST}")
file(REMOVE_RECURSE "${HITFLUX_ROBOT_SCRATCH}")
file(MAKE_DIRECTORY "${HITFLUX_ROBOT_SCRATCH}")
execute_process(
  COMMAND "${HITFLUX_CODEGEN}" ${HITFLUX_CODEGEN_ARGS} --output "${HITFLUX_ROBOT_SCRATCH}"
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "hitflux_add_robot(${HITFLUX_ROBOT}): hitflux-codegen failed on "
                      "${HITFLUX_ROBOT_URDF} (${status}):\n${err}${out}")
endif()
if(out)
  message(STATUS "${out}")
endif()
foreach(kind IN ITEMS HEADER SOURCE)
  if(kind STREQUAL "HEADER")
    set(file_name "${HITFLUX_ROBOT}.hpp")
  else()
    set(file_name "${HITFLUX_ROBOT}.cpp")
  endif()
  file(GLOB_RECURSE found LIST_DIRECTORIES false "${HITFLUX_ROBOT_SCRATCH}/*${file_name}")
  list(FILTER found INCLUDE REGEX "/${file_name}$")
  list(LENGTH found n)
  if(NOT n EQUAL 1)
    message(FATAL_ERROR "hitflux_add_robot(${HITFLUX_ROBOT}): expected one ${file_name} from "
                        "${HITFLUX_CODEGEN} in ${HITFLUX_ROBOT_SCRATCH}, found ${n}")
  endif()
  get_filename_component(destination "${HITFLUX_ROBOT_${kind}}" DIRECTORY)
  file(MAKE_DIRECTORY "${destination}")
  file(RENAME "${found}" "${HITFLUX_ROBOT_${kind}}")
endforeach()
file(REMOVE_RECURSE "${HITFLUX_ROBOT_SCRATCH}")
