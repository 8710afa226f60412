# Fuzz targets (test/fuzz/*.cpp, see fuzz_support.hpp). With HITFLUX_FUZZ=ON (clang) each is a
# libFuzzer binary for .ci/fuzz; otherwise each is linked with replay_main.cpp. Either way ctest
# runs every committed corpus input and every regression input (crashes found while developing)
# once through the target: <target>_corpus.
set(HITFLUX_FUZZ_DIR ${CMAKE_CURRENT_SOURCE_DIR})

function(hitflux_add_fuzz_target name)
  if(HITFLUX_FUZZ)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    set(once -runs=0)
  else()
    add_executable(${name} ${name}.cpp replay_main.cpp)
    set(once)
  endif()
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/test)
  target_link_libraries(${name} PRIVATE hitflux_warnings hitflux_test_allocation_counter ${ARGN})
  set(inputs ${HITFLUX_FUZZ_DIR}/corpus/${name})
  if(EXISTS ${HITFLUX_FUZZ_DIR}/regressions/${name})
    list(APPEND inputs ${HITFLUX_FUZZ_DIR}/regressions/${name})
  endif()
  add_test(NAME ${name}_corpus COMMAND ${name} ${once} ${inputs})
  set_tests_properties(${name}_corpus PROPERTIES LABELS unit)
endfunction()

hitflux_add_fuzz_target(fuzz_box_qp hitflux)
if(HITFLUX_BUILD_PORT)
  hitflux_add_fuzz_target(fuzz_link_decoder hitflux_port)
  hitflux_add_fuzz_target(fuzz_controller hitflux_port hitflux_iiwa7 hitflux_testarm6)
endif()
if(HITFLUX_BUILD_CODEGEN)
  hitflux_add_fuzz_target(fuzz_urdf_front_end hitflux_codegen)
  # test_codegen (test_codegen_cli.cpp) also runs the generator's command line on every input of
  # this corpus and of its regressions: both files written, or none and an error.
endif()
