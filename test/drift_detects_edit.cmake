# cmake -DCODEGEN=exe -DROBOTS=dir -DGENERATED=dir -DSCRATCH=dir -DDRIFT_SCRIPT=file -P drift_detects_edit.cmake
# The drift check must pass on an untouched copy of generated/iiwa7 and fail
# once one character of it is edited by hand.
set(copy "${SCRATCH}/committed_copy")
file(REMOVE_RECURSE "${SCRATCH}")
file(COPY "${GENERATED}/iiwa7/" DESTINATION "${copy}")
set(check_command ${CMAKE_COMMAND} -DCODEGEN=${CODEGEN} -DURDF=${ROBOTS}/iiwa7.urdf
    -DCOMMITTED=${copy} -DNAME=iiwa7 -DSCRATCH=${SCRATCH}/regenerated -P ${DRIFT_SCRIPT})
execute_process(COMMAND ${check_command} RESULT_VARIABLE clean OUTPUT_QUIET ERROR_QUIET)
if(NOT clean EQUAL 0)
  message(FATAL_ERROR "drift check failed on an untouched copy of generated/iiwa7")
endif()
file(READ "${copy}/iiwa7.cpp" text)
string(REPLACE "const double v0 = " "const double v0 = 1.0 + " text "${text}")
file(WRITE "${copy}/iiwa7.cpp" "${text}")
execute_process(COMMAND ${check_command} RESULT_VARIABLE edited OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(edited EQUAL 0)
  message(FATAL_ERROR "drift check passed although generated iiwa7.cpp was edited by hand")
endif()
string(FIND "${out}${err}" "iiwa7.cpp" named)
if(named EQUAL -1)
  message(FATAL_ERROR "drift check failed but did not name the edited file:\n${out}${err}")
endif()
message(STATUS "drift check: passes on the committed files, fails on a hand edit (ok)")
