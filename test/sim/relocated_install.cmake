# An install of this build, copied to another directory (the install prefix itself removed), runs
# `hitflux-sim hit` (with its viewer page) and `hitflux-plan place` from a working directory
# outside the source and build trees, with a cleared environment; the installed executables hold
# neither tree's path; a missing data file is an error naming its path.
#   cmake -DBUILD_DIR=... -DSOURCE_DIR=... -DSCRATCH=... -P relocated_install.cmake
foreach(v BUILD_DIR SOURCE_DIR SCRATCH)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "relocated_install.cmake: -D${v}=... is required")
  endif()
endforeach()

function(run_checked what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT code EQUAL 0)
    message(FATAL_ERROR "${what} failed (${code}):\n${out}\n${err}")
  endif()
  set(run_output "${out}${err}" PARENT_SCOPE)
endfunction()

file(REMOVE_RECURSE ${SCRATCH})
set(prefix ${SCRATCH}/prefix)
run_checked("install" ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${prefix})
# The copy lives outside both trees (under the system's temporary directory).
string(RANDOM LENGTH 10 tag)
set(moved /tmp/hitflux-relocated-${tag})
file(REMOVE_RECURSE ${moved})
file(COPY ${prefix}/ DESTINATION ${moved}/prefix)
file(REMOVE_RECURSE ${prefix})
set(work ${moved}/work)
file(MAKE_DIRECTORY ${work})

foreach(exe hitflux-sim hitflux-plan)
  file(STRINGS ${moved}/prefix/bin/${exe} text)
  foreach(tree ${SOURCE_DIR} ${BUILD_DIR})
    string(FIND "${text}" "${tree}" at)
    if(NOT at EQUAL -1)
      file(REMOVE_RECURSE ${moved})
      message(FATAL_ERROR "installed ${exe} contains the path ${tree}")
    endif()
  endforeach()
endforeach()

set(bin ${moved}/prefix/bin)
set(clean env -i PATH=/usr/bin:/bin HOME=${work})
# A short hit: the default scenario's duration bound, which the run ends well before.
execute_process(COMMAND ${clean} ${bin}/hitflux-sim hit --output out_hit
                WORKING_DIRECTORY ${work} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0 OR NOT EXISTS ${work}/out_hit/hit_viewer.html)
  file(REMOVE_RECURSE ${moved})
  message(FATAL_ERROR "relocated hitflux-sim hit failed (${code}):\n${out}\n${err}")
endif()
file(STRINGS ${work}/out_hit/hit_viewer.html replay_lines REGEX "\"format\": \"hitflux-replay\""
     LIMIT_COUNT 1)
if(NOT replay_lines)
  file(REMOVE_RECURSE ${moved})
  message(FATAL_ERROR "the relocated viewer page holds no replay")
endif()
message(STATUS "relocated hit:\n${out}")

execute_process(COMMAND ${clean} ${bin}/hitflux-plan place --seeds 30 --output out_place
                WORKING_DIRECTORY ${work} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT code EQUAL 0 OR NOT EXISTS ${work}/out_place/place_viewer.html)
  file(REMOVE_RECURSE ${moved})
  message(FATAL_ERROR "relocated hitflux-plan place failed (${code}):\n${out}\n${err}")
endif()

# Missing data files: each an error naming the full path.
set(three ${moved}/prefix/share/hitflux/viewer/three.module.min.js)
file(REMOVE ${three})
execute_process(COMMAND ${clean} ${bin}/hitflux-sim hit --output out_missing
                WORKING_DIRECTORY ${work} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "${three} is missing" named)
if(code EQUAL 0 OR named EQUAL -1)
  file(REMOVE_RECURSE ${moved})
  message(FATAL_ERROR "a missing three.js gave (${code}):\n${out}\n${err}")
endif()
set(scenario ${moved}/prefix/share/hitflux/scenarios/place_default.toml)
file(REMOVE ${scenario})
execute_process(COMMAND ${clean} ${bin}/hitflux-plan place --seeds 30 --output out_missing
                WORKING_DIRECTORY ${work} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${err}" "${scenario}: cannot open the scenario file" named)
file(REMOVE_RECURSE ${moved})
if(code EQUAL 0 OR named EQUAL -1)
  message(FATAL_ERROR "a missing place_default.toml gave (${code}):\n${out}\n${err}")
endif()
message(STATUS "relocated install: hit, place and both missing-file errors as expected")
