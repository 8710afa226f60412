# Fake KUKA FRI client SDK 1.15 for hitflux's tests: header-only (the
# connection is a real UDP socket), written from the documented interface.
# find_package(FRIClient CONFIG) with FRIClient_DIR pointing here gives
# FRIClient::FRIClient; the SDK's version is in friClientVersion.h, as with the
# SDK's CMake packaging (whose package version is its own, 1.0.0).
# FRIClient_FAKE tells hitflux's tests that the fake's robot side is there.
set(FRIClient_VERSION 1.0.0)
set(FRIClient_FAKE TRUE)
if(NOT TARGET FRIClient::FRIClient)
  add_library(FRIClient::FRIClient INTERFACE IMPORTED)
  set_target_properties(FRIClient::FRIClient PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CMAKE_CURRENT_LIST_DIR};${CMAKE_CURRENT_LIST_DIR}/../include")
endif()
set(FRIClient_FOUND TRUE)
