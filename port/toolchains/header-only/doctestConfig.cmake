# doctest::doctest for a cross build (selected by port/toolchains/*.cmake through doctest_DIR).
# Debian's doctest config exports the host's /usr/include as include directory, which would put
# the host's C library headers in front of the target's. This one exposes the doctest header
# directory alone, through a symbolic link in the build tree.
#   HITFLUX_HOST_DOCTEST_INCLUDE_DIR: directory holding doctest/doctest.h (default /usr/include)
set(HITFLUX_HOST_DOCTEST_INCLUDE_DIR /usr/include CACHE PATH "Host directory holding doctest/doctest.h")
if(NOT EXISTS "${HITFLUX_HOST_DOCTEST_INCLUDE_DIR}/doctest/doctest.h")
  set(doctest_FOUND FALSE)
  set(doctest_NOT_FOUND_MESSAGE
      "HITFLUX_HOST_DOCTEST_INCLUDE_DIR=${HITFLUX_HOST_DOCTEST_INCLUDE_DIR} has no doctest/doctest.h "
      "(on Debian: apt-get install doctest-dev)")
  return()
endif()
set(_hitflux_doctest_view "${CMAKE_BINARY_DIR}/hitflux-host-headers/doctest")
file(MAKE_DIRECTORY "${_hitflux_doctest_view}")
file(CREATE_LINK "${HITFLUX_HOST_DOCTEST_INCLUDE_DIR}/doctest" "${_hitflux_doctest_view}/doctest"
     SYMBOLIC)
if(NOT TARGET doctest::doctest)
  add_library(doctest::doctest INTERFACE IMPORTED)
  set_target_properties(doctest::doctest PROPERTIES
                        INTERFACE_INCLUDE_DIRECTORIES "${_hitflux_doctest_view}")
endif()
set(doctest_FOUND TRUE)
