# Defines the STATIC library `hitflux_kdl_reference` (test/support/kdl_reference.cpp), the
# orocos-KDL reference used by tests and benchmarks. Its PUBLIC include directory is test/, so
# consumers include "support/kdl_reference.hpp", "support/random_configurations.hpp" and
# "bench/bench_kdl_fixture.hpp"; only Eigen is a PUBLIC dependency, KDL and kdl_parser stay
# private to the .cpp (they still reach the link line of executables, the library is static).
#
# Expects: find_package(Eigen3 3.4 REQUIRED NO_MODULE) already done and HITFLUX_SOURCE_DIR set
# to the repository root.
#
# orocos_kdl: Debian's orocos_kdl-config.cmake sets only variables (orocos_kdl_LIBRARIES is the
# bare name "orocos-kdl", orocos_kdl_INCLUDE_DIRS only Eigen's); newer upstream configs export
# a target `orocos-kdl`. Both are wrapped into hitflux::orocos_kdl.
#
# kdl_parser, first hit wins, wrapped into hitflux::kdl_parser:
#   1. an existing target kdl_parser::kdl_parser (an ament build already found it);
#   2. find_path + find_library for the header, the library and the headers it includes;
#   3. pkg-config `kdl_parser`;
#   4. find_package(kdl_parser CONFIG).
# The config package is tried last on purpose: Debian's is catkin-generated, sets variables
# but no targets, and find_package()s urdf -> pluginlib -> ament_cmake_core, which runs
# python3 and stops configuration with a FATAL_ERROR when the python3 first on PATH lacks
# ament_package. pkg-config fails on Debian 12 too (kdl_parser.pc -> urdf.pc requires the
# missing pluginlib.pc). The shared library carries its own dependencies (DT_NEEDED), so the
# direct search needs nothing else to link.
#
# KDL and kdl_parser headers reach the compiler as SYSTEM includes (imported targets), so
# warnings in them never trip the project's -Werror.

include_guard(GLOBAL)

if(NOT DEFINED HITFLUX_SOURCE_DIR)
  message(FATAL_ERROR "kdl.cmake: set HITFLUX_SOURCE_DIR to the hitflux repository root")
endif()
if(NOT TARGET Eigen3::Eigen)
  message(FATAL_ERROR "kdl.cmake: call find_package(Eigen3 3.4 REQUIRED NO_MODULE) first")
endif()

# --- orocos_kdl -------------------------------------------------------------------------------
find_package(orocos_kdl CONFIG REQUIRED)

if(NOT TARGET hitflux::orocos_kdl)
  find_path(HITFLUX_OROCOS_KDL_INCLUDE_DIR kdl/chaindynparam.hpp
            HINTS ${orocos_kdl_INCLUDE_DIRS} "${orocos_kdl_DIR}/../../../../include")
  if(NOT HITFLUX_OROCOS_KDL_INCLUDE_DIR)
    message(FATAL_ERROR "kdl.cmake: orocos_kdl found at ${orocos_kdl_DIR} but not its header "
                        "kdl/chaindynparam.hpp")
  endif()
  add_library(hitflux::orocos_kdl INTERFACE IMPORTED GLOBAL)
  set_target_properties(hitflux::orocos_kdl PROPERTIES
                        INTERFACE_INCLUDE_DIRECTORIES "${HITFLUX_OROCOS_KDL_INCLUDE_DIR}")
  if(TARGET orocos-kdl)
    target_link_libraries(hitflux::orocos_kdl INTERFACE orocos-kdl)
  else()
    find_library(HITFLUX_OROCOS_KDL_LIBRARY NAMES orocos-kdl
                 HINTS ${orocos_kdl_LIBRARY_DIRS} "${orocos_kdl_DIR}/../..")
    if(NOT HITFLUX_OROCOS_KDL_LIBRARY)
      message(FATAL_ERROR "kdl.cmake: orocos_kdl found at ${orocos_kdl_DIR} but not its "
                          "library liborocos-kdl")
    endif()
    target_link_libraries(hitflux::orocos_kdl INTERFACE "${HITFLUX_OROCOS_KDL_LIBRARY}")
  endif()
  target_link_libraries(hitflux::orocos_kdl INTERFACE Eigen3::Eigen)
endif()

# --- kdl_parser -------------------------------------------------------------------------------
if(NOT TARGET hitflux::kdl_parser)
  set(_hitflux_kdl_parser_via "")
  add_library(hitflux::kdl_parser INTERFACE IMPORTED GLOBAL)

  if(TARGET kdl_parser::kdl_parser)
    target_link_libraries(hitflux::kdl_parser INTERFACE kdl_parser::kdl_parser)
    set(_hitflux_kdl_parser_via "target kdl_parser::kdl_parser")
  endif()

  if(NOT _hitflux_kdl_parser_via)
    find_path(HITFLUX_KDL_PARSER_INCLUDE_DIR kdl_parser/kdl_parser.hpp)
    find_library(HITFLUX_KDL_PARSER_LIBRARY NAMES kdl_parser)
    # kdl_parser.hpp includes <urdf_model/model.h> (urdfdom_headers) and, depending on the
    # version, <tinyxml2.h> and <tinyxml.h>.
    find_path(HITFLUX_URDFDOM_HEADERS_INCLUDE_DIR urdf_model/model.h
              PATH_SUFFIXES urdfdom_headers)
    find_path(HITFLUX_TINYXML2_INCLUDE_DIR tinyxml2.h)
    find_path(HITFLUX_TINYXML_INCLUDE_DIR tinyxml.h)
    mark_as_advanced(HITFLUX_KDL_PARSER_INCLUDE_DIR HITFLUX_KDL_PARSER_LIBRARY
                     HITFLUX_URDFDOM_HEADERS_INCLUDE_DIR HITFLUX_TINYXML2_INCLUDE_DIR
                     HITFLUX_TINYXML_INCLUDE_DIR)
    if(HITFLUX_KDL_PARSER_INCLUDE_DIR AND HITFLUX_KDL_PARSER_LIBRARY
       AND HITFLUX_URDFDOM_HEADERS_INCLUDE_DIR)
      set(_hitflux_kdl_parser_includes "${HITFLUX_KDL_PARSER_INCLUDE_DIR}"
                                       "${HITFLUX_URDFDOM_HEADERS_INCLUDE_DIR}")
      foreach(_hitflux_dir IN ITEMS "${HITFLUX_TINYXML2_INCLUDE_DIR}"
                                    "${HITFLUX_TINYXML_INCLUDE_DIR}")
        if(_hitflux_dir)
          list(APPEND _hitflux_kdl_parser_includes "${_hitflux_dir}")
        endif()
      endforeach()
      list(REMOVE_DUPLICATES _hitflux_kdl_parser_includes)
      set_target_properties(hitflux::kdl_parser PROPERTIES
                            INTERFACE_INCLUDE_DIRECTORIES "${_hitflux_kdl_parser_includes}")
      target_link_libraries(hitflux::kdl_parser INTERFACE "${HITFLUX_KDL_PARSER_LIBRARY}")
      set(_hitflux_kdl_parser_via "find_path/find_library (${HITFLUX_KDL_PARSER_LIBRARY})")
    endif()
  endif()

  if(NOT _hitflux_kdl_parser_via)
    find_package(PkgConfig QUIET)
    if(PKG_CONFIG_FOUND)
      pkg_check_modules(HITFLUX_PC_KDL_PARSER QUIET IMPORTED_TARGET GLOBAL kdl_parser)
      if(HITFLUX_PC_KDL_PARSER_FOUND)
        target_link_libraries(hitflux::kdl_parser INTERFACE PkgConfig::HITFLUX_PC_KDL_PARSER)
        set(_hitflux_kdl_parser_via "pkg-config")
      endif()
    endif()
  endif()

  if(NOT _hitflux_kdl_parser_via)
    find_package(kdl_parser CONFIG QUIET)
    if(kdl_parser_FOUND)
      if(TARGET kdl_parser::kdl_parser)
        target_link_libraries(hitflux::kdl_parser INTERFACE kdl_parser::kdl_parser)
      else()
        set_target_properties(hitflux::kdl_parser PROPERTIES
                              INTERFACE_INCLUDE_DIRECTORIES "${kdl_parser_INCLUDE_DIRS}")
        target_link_libraries(hitflux::kdl_parser INTERFACE ${kdl_parser_LIBRARIES})
      endif()
      set(_hitflux_kdl_parser_via "find_package(kdl_parser CONFIG) at ${kdl_parser_DIR}")
    endif()
  endif()

  if(NOT _hitflux_kdl_parser_via)
    message(FATAL_ERROR
            "kdl.cmake: kdl_parser not found (needs kdl_parser/kdl_parser.hpp, libkdl_parser and "
            "urdf_model/model.h; on Debian: apt-get install libkdl-parser-dev liburdfdom-dev)")
  endif()
  message(STATUS "hitflux: kdl_parser via ${_hitflux_kdl_parser_via}")
  target_link_libraries(hitflux::kdl_parser INTERFACE hitflux::orocos_kdl)
endif()

# --- hitflux_kdl_reference --------------------------------------------------------------------
if(NOT TARGET hitflux_kdl_reference)
  add_library(hitflux_kdl_reference STATIC "${HITFLUX_SOURCE_DIR}/test/support/kdl_reference.cpp")
  target_compile_features(hitflux_kdl_reference PUBLIC cxx_std_20)
  target_include_directories(hitflux_kdl_reference PUBLIC "${HITFLUX_SOURCE_DIR}/test")
  target_link_libraries(hitflux_kdl_reference
                        PUBLIC Eigen3::Eigen
                        PRIVATE hitflux::kdl_parser hitflux::orocos_kdl)
endif()
