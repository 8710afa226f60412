# Tests of the port layer; each part registers its own.
include(${CMAKE_CURRENT_SOURCE_DIR}/guard.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/emulator.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/rt.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/fri.cmake OPTIONAL)
include(${CMAKE_CURRENT_SOURCE_DIR}/faults.cmake OPTIONAL)
