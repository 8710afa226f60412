# KUKA FRI adapter (port/fri): needs the user's FRI client SDK, found with
# find_package(FRIClient CONFIG) (point FRIClient_DIR at its FRIClientConfig.cmake).
# HITFLUX_WITH_FRI: AUTO builds it when found, ON fails when not found, OFF skips.
set(HITFLUX_WITH_FRI AUTO CACHE STRING "Build the KUKA FRI adapter: AUTO, ON or OFF")
set_property(CACHE HITFLUX_WITH_FRI PROPERTY STRINGS AUTO ON OFF)
string(TOUPPER "${HITFLUX_WITH_FRI}" _hitflux_with_fri)
if(NOT _hitflux_with_fri STREQUAL "AUTO")
  if(HITFLUX_WITH_FRI)
    set(_hitflux_with_fri ON)
  else()
    set(_hitflux_with_fri OFF)
  endif()
endif()

set(HITFLUX_HAVE_FRI OFF)
if(NOT _hitflux_with_fri STREQUAL "OFF")
  find_package(FRIClient CONFIG QUIET)
  if(FRIClient_FOUND AND TARGET FRIClient::FRIClient)
    set(HITFLUX_HAVE_FRI ON)
  elseif(_hitflux_with_fri STREQUAL "ON")
    message(FATAL_ERROR "HITFLUX_WITH_FRI=ON but KUKA's FRI client SDK was not found "
                        "(find_package(FRIClient CONFIG) with FRIClient_DIR='${FRIClient_DIR}'): "
                        "set FRIClient_DIR to the directory holding FRIClientConfig.cmake, "
                        "or use HITFLUX_WITH_FRI=AUTO/OFF")
  endif()
endif()
if(NOT HITFLUX_HAVE_FRI)
  message(STATUS "hitflux: FRI adapter not built (HITFLUX_WITH_FRI=${HITFLUX_WITH_FRI}, "
                 "FRIClient found: ${FRIClient_FOUND})")
  return()
endif()
if(NOT TARGET hitflux_port_rt)
  message(FATAL_ERROR "the FRI adapter needs the RT runner (port/rt, Linux only)")
endif()
# The SDK's own version is in its friClientVersion.h (the CMake package has its own version).
get_target_property(_hitflux_fri_includes FRIClient::FRIClient INTERFACE_INCLUDE_DIRECTORIES)
find_file(HITFLUX_FRI_VERSION_HEADER friClientVersion.h PATHS ${_hitflux_fri_includes} NO_DEFAULT_PATH
          NO_CMAKE_FIND_ROOT_PATH NO_CACHE)
set(HITFLUX_FRI_SDK_VERSION unknown)
if(HITFLUX_FRI_VERSION_HEADER)
  file(STRINGS ${HITFLUX_FRI_VERSION_HEADER} _hitflux_fri_version
       REGEX "#define FRI_CLIENT_VERSION_(MAJOR|MINOR) ")
  string(REGEX REPLACE ".*MAJOR ([0-9]+).*" "\\1" _hitflux_fri_major "${_hitflux_fri_version}")
  string(REGEX REPLACE ".*MINOR ([0-9]+).*" "\\1" _hitflux_fri_minor "${_hitflux_fri_version}")
  set(HITFLUX_FRI_SDK_VERSION ${_hitflux_fri_major}.${_hitflux_fri_minor})
endif()
message(STATUS "hitflux: FRI adapter built against FRI client SDK ${HITFLUX_FRI_SDK_VERSION} "
               "(${FRIClient_DIR})")

add_library(hitflux_port_fri STATIC ${CMAKE_CURRENT_LIST_DIR}/fri_client_adapter.cpp
            ${CMAKE_CURRENT_LIST_DIR}/fri_udp_connection.cpp)
add_library(hitflux::port_fri ALIAS hitflux_port_fri)
target_include_directories(hitflux_port_fri PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_LIST_DIR}/include>)
target_link_libraries(hitflux_port_fri PUBLIC hitflux_port FRIClient::FRIClient
                      PRIVATE $<BUILD_INTERFACE:hitflux_warnings>)

# The program's handler: the hitting controller on the iiwa 7 model through the
# safety guard, unless the build names other sources.
if(NOT DEFINED HITFLUX_FRI_CLIENT_HANDLER_SOURCES)
  set(HITFLUX_FRI_CLIENT_HANDLER_SOURCES ${CMAKE_CURRENT_LIST_DIR}/hitting_handler.cpp)
  set(HITFLUX_FRI_CLIENT_HANDLER_LIBRARIES hitflux_iiwa7 hitflux_port)
endif()
add_executable(hitflux-fri-client ${CMAKE_CURRENT_LIST_DIR}/fri_client_main.cpp
               ${HITFLUX_FRI_CLIENT_HANDLER_SOURCES})
target_link_libraries(hitflux-fri-client PRIVATE hitflux_port_fri hitflux_port_rt hitflux_warnings
                      ${HITFLUX_FRI_CLIENT_HANDLER_LIBRARIES})
