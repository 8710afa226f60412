# Fake KUKA FRI client SDK 2.7 for hitflux's tests: header-only, written
# from the documented interface. find_package(FRIClient CONFIG) with
# FRIClient_DIR pointing here gives FRIClient::FRIClient.
set(FRIClient_VERSION 2.7)
if(NOT TARGET FRIClient::FRIClient)
  add_library(FRIClient::FRIClient INTERFACE IMPORTED)
  set_target_properties(FRIClient::FRIClient PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${CMAKE_CURRENT_LIST_DIR};${CMAKE_CURRENT_LIST_DIR}/../include")
endif()
set(FRIClient_FOUND TRUE)
