# FRI adapter tests: port/fri built through its part.cmake against the fake
# SDK (test/port/fake_fri) in both variants, 1.15 and 2.7, each running the
# adapter unit test and the program; and HITFLUX_WITH_FRI=ON without an SDK
# failing at configure time. In a cross build the project is built with the
# same toolchain and its programs run under the same emulator (qemu).
foreach(major 1 2)
  add_test(NAME fri_adapter_fake_sdk_v${major}
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DFAKE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fake_fri/v${major} -DMAJOR=${major}
                   -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/fri_v${major}
                   -DCXX=${CMAKE_CXX_COMPILER} -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}
                   -DSANITIZE=${HITFLUX_SANITIZE}
                   "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/fri_project/run.cmake)
  set_tests_properties(fri_adapter_fake_sdk_v${major} PROPERTIES TIMEOUT 900)
endforeach()
add_test(NAME fri_with_fri_on_without_sdk_fails
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DFAKE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fake_fri/no_such_sdk -DMAJOR=0
                 -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/fri_missing -DCXX=${CMAKE_CXX_COMPILER}
                 -DEXPECT_CONFIGURE_FAILURE=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/fri_project/run.cmake)
