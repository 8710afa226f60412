# cmake -DCODEGEN=exe -DURDF=file -DCOMMITTED=dir -DNAME=robot -DSCRATCH=dir -P check_drift.cmake
# Regenerates NAME from URDF into SCRATCH and fails (non-zero exit) when any
# file differs from COMMITTED/hitflux/robots/NAME.hpp or COMMITTED/NAME.cpp.
foreach(var CODEGEN URDF COMMITTED NAME SCRATCH)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_drift.cmake: -D${var}=... is required")
  endif()
endforeach()
file(REMOVE_RECURSE "${SCRATCH}")
execute_process(COMMAND "${CODEGEN}" "${URDF}" --output "${SCRATCH}"
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "hitflux-codegen failed on ${URDF}:\n${out}${err}")
endif()
set(drifted)
foreach(file "hitflux/robots/${NAME}.hpp" "${NAME}.cpp")
  set(committed_file "${COMMITTED}/${file}")
  if(NOT EXISTS "${committed_file}")
    list(APPEND drifted "${committed_file} (missing)")
    continue()
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files "${committed_file}" "${SCRATCH}/${file}"
                  RESULT_VARIABLE differs)
  if(NOT differs EQUAL 0)
    list(APPEND drifted "${committed_file}")
  endif()
endforeach()
if(drifted)
  list(JOIN drifted "\n  " listing)
  message(FATAL_ERROR "generated code drift: these committed files differ from what "
                      "hitflux-codegen produces now:\n  ${listing}\n"
                      "Regenerate with:\n  ${CODEGEN} ${URDF} --output ${COMMITTED}\n"
                      "(or fix the hand edit), then commit the result.")
endif()
message(STATUS "generated/${NAME} matches hitflux-codegen")
