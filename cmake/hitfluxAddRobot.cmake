# hitflux_add_robot(NAME URDF file [CONFIG file] [BASE link] [TIP link]
#                   [TOOL_XYZ x y z] [TOOL_RPY r p y])
#
# Generates the model of a serial chain from its URDF with hitflux-codegen at build time (again
# whenever the URDF, the config file or the generator changes) into the build tree, and defines
# the static library target NAME (and NAME_codegen, the generation step alone): its header is <hitflux/robots/NAME.hpp>, its types are in
# namespace hitflux::robots::NAME, and it links hitflux::hitflux.
#
#   URDF      the robot description (relative paths: from the calling CMakeLists.txt)
#   CONFIG    a generator config file (key = value lines: base, tip, tool_xyz, tool_rpy)
#   BASE/TIP  the chain's first and last links
#   TOOL_XYZ  tool point in the tip link's frame (m); TOOL_RPY its orientation (rad)
#
# The generator runs on the build machine. In a native build it is the package's hitflux::codegen
# (or, inside hitflux's own build, the hitflux-codegen target). In a cross build (the package and
# the project built for another processor) the cross-compiled generator cannot run; name a
# generator built for the build machine with
#   -DHITFLUX_HOST_CODEGEN=/path/to/bin/hitflux-codegen   or
#   -DHITFLUX_HOST_PREFIX=/host/install/prefix             (its bin/hitflux-codegen)
# (also read from the environment variables of the same names).
#
# The generated functions get AVX2 versions (HITFLUX_TARGET_CLONES, include/hitflux/generated_code.hpp)
# when the package was built with them and this project's compiler supports them too; a project
# sets HITFLUX_TARGET_CLONES to OFF to build plain functions only.

include_guard(GLOBAL)
include(CheckCXXSourceCompiles)

# hitflux_check_target_clones(out): ON when this project's C++ compiler builds function
# multiversioning as the generated code uses it (GCC on x86-64 with ifunc support).
function(hitflux_check_target_clones out)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # (Clang: see include/hitflux/generated_code.hpp.)
    set(${out} OFF PARENT_SCOPE)
    return()
  endif()
  check_cxx_source_compiles([=[
    #if !defined(__x86_64__)
    #error not x86-64
    #endif
    __attribute__((target_clones("avx2", "default"))) int twice(int x) { return 2 * x; }
    __attribute__((target("default"))) int once(int x) { return x; }
    __attribute__((target("avx2"))) int once(int x) { return x; }
    int main(int argc, char**) { return twice(argc) - once(2 * argc); }
  ]=] HITFLUX_TOOLCHAIN_HAS_TARGET_CLONES)
  if(HITFLUX_TOOLCHAIN_HAS_TARGET_CLONES)
    set(${out} ON PARENT_SCOPE)
  else()
    set(${out} OFF PARENT_SCOPE)
  endif()
endfunction()

# The generator command for this project: sets out to a path (or a generator expression).
function(_hitflux_codegen_command robot out)
  set(host_codegen "${HITFLUX_HOST_CODEGEN}")
  if(NOT host_codegen AND DEFINED ENV{HITFLUX_HOST_CODEGEN})
    set(host_codegen "$ENV{HITFLUX_HOST_CODEGEN}")
  endif()
  set(host_prefix "${HITFLUX_HOST_PREFIX}")
  if(NOT host_prefix AND DEFINED ENV{HITFLUX_HOST_PREFIX})
    set(host_prefix "$ENV{HITFLUX_HOST_PREFIX}")
  endif()
  if(NOT host_codegen AND host_prefix)
    set(host_codegen "${host_prefix}/bin/hitflux-codegen")
  endif()
  if(host_codegen)
    if(NOT EXISTS "${host_codegen}" OR IS_DIRECTORY "${host_codegen}")
      message(FATAL_ERROR "hitflux_add_robot(${robot}): the host generator '${host_codegen}' "
                          "(HITFLUX_HOST_CODEGEN / HITFLUX_HOST_PREFIX) does not exist")
    endif()
    set(${out} "${host_codegen}" PARENT_SCOPE)
    return()
  endif()
  if(CMAKE_CROSSCOMPILING)
    message(FATAL_ERROR "hitflux_add_robot(${robot}): this is a cross build (for "
                        "${CMAKE_SYSTEM_PROCESSOR}), so the generator must be one built for the build "
                        "machine: set HITFLUX_HOST_PREFIX to a host install of hitflux (its "
                        "bin/hitflux-codegen is used) or HITFLUX_HOST_CODEGEN to the generator itself")
  endif()
  if(TARGET hitflux-codegen)
    set(${out} "$<TARGET_FILE:hitflux-codegen>" PARENT_SCOPE)
  elseif(TARGET hitflux::codegen)
    set(${out} "$<TARGET_FILE:hitflux::codegen>" PARENT_SCOPE)
  else()
    message(FATAL_ERROR "hitflux_add_robot(${robot}): this hitflux package holds no generator "
                        "(it was built with HITFLUX_BUILD_CODEGEN=OFF): set HITFLUX_HOST_PREFIX to "
                        "an install of hitflux that has bin/hitflux-codegen, or HITFLUX_HOST_CODEGEN")
  endif()
endfunction()

function(_hitflux_check_vector robot keyword values)
  list(LENGTH values n)
  if(NOT n EQUAL 3)
    message(FATAL_ERROR "hitflux_add_robot(${robot}): ${keyword} takes 3 numbers, got ${n} "
                        "('${values}')")
  endif()
  foreach(v IN LISTS values)
    if(NOT v MATCHES "^[-+]?([0-9]+\\.?[0-9]*|\\.[0-9]+)([eE][-+]?[0-9]+)?$")
      message(FATAL_ERROR "hitflux_add_robot(${robot}): ${keyword} value '${v}' is not a number")
    endif()
  endforeach()
endfunction()

function(hitflux_add_robot robot)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "URDF;CONFIG;BASE;TIP" "TOOL_XYZ;TOOL_RPY")
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "hitflux_add_robot(${robot}): unknown arguments '${arg_UNPARSED_ARGUMENTS}' "
                        "(expected URDF, CONFIG, BASE, TIP, TOOL_XYZ, TOOL_RPY)")
  endif()
  if(NOT robot MATCHES "^[A-Za-z_][A-Za-z0-9_]*$")
    message(FATAL_ERROR "hitflux_add_robot(${robot}): the name must be a C++ identifier "
                        "(it is the namespace hitflux::robots::NAME and the header NAME.hpp)")
  endif()
  if(TARGET ${robot})
    message(FATAL_ERROR "hitflux_add_robot(${robot}): a target named '${robot}' already exists")
  endif()
  foreach(keyword IN ITEMS URDF CONFIG BASE TIP)
    if(keyword IN_LIST arg_KEYWORDS_MISSING_VALUES)
      message(FATAL_ERROR "hitflux_add_robot(${robot}): ${keyword} needs a value")
    endif()
  endforeach()
  if(NOT arg_URDF)
    message(FATAL_ERROR "hitflux_add_robot(${robot}): URDF file not given")
  endif()
  get_filename_component(urdf "${arg_URDF}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
  if(NOT EXISTS "${urdf}" OR IS_DIRECTORY "${urdf}")
    message(FATAL_ERROR "hitflux_add_robot(${robot}): URDF file '${urdf}' does not exist")
  endif()

  set(depends "${urdf}")
  set(args "${urdf}" --name "${robot}")
  if(arg_CONFIG)
    get_filename_component(config "${arg_CONFIG}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    if(NOT EXISTS "${config}" OR IS_DIRECTORY "${config}")
      message(FATAL_ERROR "hitflux_add_robot(${robot}): config file '${config}' does not exist")
    endif()
    list(APPEND depends "${config}")
    list(APPEND args --config "${config}")
  endif()
  # The generator also reads <urdf stem>.codegen next to the URDF when there is one.
  get_filename_component(urdf_dir "${urdf}" DIRECTORY)
  get_filename_component(urdf_stem "${urdf}" NAME_WLE)
  if(EXISTS "${urdf_dir}/${urdf_stem}.codegen")
    list(APPEND depends "${urdf_dir}/${urdf_stem}.codegen")
  endif()
  if(arg_BASE)
    list(APPEND args --base "${arg_BASE}")
  endif()
  if(arg_TIP)
    list(APPEND args --tip "${arg_TIP}")
  endif()
  foreach(keyword IN ITEMS TOOL_XYZ TOOL_RPY)
    if(keyword IN_LIST arg_KEYWORDS_MISSING_VALUES)
      message(FATAL_ERROR "hitflux_add_robot(${robot}): ${keyword} takes 3 numbers, got none")
    endif()
    if(DEFINED arg_${keyword})
      _hitflux_check_vector(${robot} ${keyword} "${arg_${keyword}}")
      string(TOLOWER "${keyword}" option)
      string(REPLACE "_" "-" option "${option}")
      list(APPEND args --${option} ${arg_${keyword}})
    endif()
  endforeach()

  _hitflux_codegen_command(${robot} codegen)
  if(NOT codegen MATCHES "^\\$<")
    list(APPEND depends "${codegen}")
  elseif(TARGET hitflux-codegen)
    list(APPEND depends hitflux-codegen)
  else()
    list(APPEND depends "${codegen}")
  endif()

  set(root "${CMAKE_CURRENT_BINARY_DIR}/hitflux_robots/${robot}")
  set(header "${root}/include/hitflux/robots/${robot}.hpp")
  set(source "${root}/include/hitflux/robots/${robot}.cpp")
  set(request "${root}/codegen_request.cmake")
  string(REPLACE ";" "]==] [==[" quoted_args "${args}")
  file(GENERATE OUTPUT "${request}" CONTENT
"set(HITFLUX_CODEGEN [==[${codegen}]==])
set(HITFLUX_CODEGEN_ARGS [==[${quoted_args}]==])
set(HITFLUX_ROBOT [==[${robot}]==])
set(HITFLUX_ROBOT_URDF [==[${urdf}]==])
set(HITFLUX_ROBOT_SCRATCH [==[${root}/scratch]==])
set(HITFLUX_ROBOT_HEADER [==[${header}]==])
set(HITFLUX_ROBOT_SOURCE [==[${source}]==])
")
  add_custom_command(
    OUTPUT "${header}" "${source}"
    COMMAND "${CMAKE_COMMAND}" -DREQUEST=${request}
            -P "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/hitfluxRunCodegen.cmake"
    DEPENDS ${depends} "${request}" "${CMAKE_CURRENT_FUNCTION_LIST_DIR}/hitfluxRunCodegen.cmake"
    COMMENT "hitflux-codegen: ${robot} from ${urdf}"
    VERBATIM)
  # NAME_codegen: the generation step alone (cmake --build . --target NAME_codegen).
  add_custom_target(${robot}_codegen DEPENDS "${header}" "${source}")
  add_library(${robot} STATIC "${source}" "${header}")
  add_dependencies(${robot} ${robot}_codegen)
  target_include_directories(${robot} PUBLIC "$<BUILD_INTERFACE:${root}/include>")
  target_link_libraries(${robot} PUBLIC hitflux::hitflux)

  set(clones OFF)
  get_property(in_hitflux_build GLOBAL PROPERTY HITFLUX_HAVE_TARGET_CLONES SET)
  if(in_hitflux_build)
    # In hitflux's own build (or a project that adds it as a subdirectory): the shipped robots'.
    get_property(clones GLOBAL PROPERTY HITFLUX_HAVE_TARGET_CLONES)
  elseif(hitflux_TARGET_CLONES AND (NOT DEFINED HITFLUX_TARGET_CLONES OR HITFLUX_TARGET_CLONES))
    hitflux_check_target_clones(clones)
  endif()
  if(clones)
    target_compile_definitions(${robot} PRIVATE HITFLUX_TARGET_CLONES)
  endif()
endfunction()

