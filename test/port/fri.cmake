# FRI adapter tests: port/fri built through its part.cmake against the fake
# SDK (test/port/fake_fri) in both variants, 1.15 and 2.7, each running the
# adapter unit test, the program's argument checks and the stop check (SIGTERM
# and SIGINT with no robot: exit within 100 ms); and HITFLUX_WITH_FRI=ON
# without an SDK failing at configure time. The sub-project links the
# libraries this build made (named in a generated file), so it compiles only
# the adapter, the program and the tests. In a cross build it uses the same
# toolchain and its programs run under the same emulator (qemu).
set(_hitflux_fri_built ${HITFLUX_TEST_SCRATCH_DIR}/fri_built_libraries.cmake)
file(GENERATE OUTPUT ${_hitflux_fri_built} CONTENT
"set(HITFLUX_BUILT_CORE \"$<TARGET_FILE:hitflux>\")
set(HITFLUX_BUILT_IIWA7 \"$<TARGET_FILE:hitflux_iiwa7>\")
set(HITFLUX_BUILT_PORT_RT \"$<TARGET_FILE:hitflux_port_rt>\")
set(HITFLUX_BUILT_INCLUDES \"${PROJECT_SOURCE_DIR}/port/include;$<TARGET_PROPERTY:hitflux_iiwa7,INTERFACE_INCLUDE_DIRECTORIES>\")
set(HITFLUX_BUILT_DEFINITIONS \"$<TARGET_PROPERTY:hitflux_iiwa7,INTERFACE_COMPILE_DEFINITIONS>\")
")
foreach(major 1 2)
  add_test(NAME fri_adapter_fake_sdk_v${major}
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DFAKE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fake_fri/v${major} -DMAJOR=${major}
                   -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/fri_v${major}
                   -DBUILT=${_hitflux_fri_built}
                   -DCXX=${CMAKE_CXX_COMPILER} -DTOOLCHAIN=${CMAKE_TOOLCHAIN_FILE}
                   -DSANITIZE=${HITFLUX_SANITIZE} -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                   "-DEMULATOR=${CMAKE_CROSSCOMPILING_EMULATOR}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/fri_project/run.cmake)
  set_tests_properties(fri_adapter_fake_sdk_v${major} PROPERTIES TIMEOUT 900 LABELS "build;slow")
endforeach()
add_test(NAME fri_with_fri_on_without_sdk_fails
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DFAKE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/fake_fri/no_such_sdk -DMAJOR=0
                 -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/fri_missing -DCXX=${CMAKE_CXX_COMPILER}
                 -DBUILT=${_hitflux_fri_built} -DEXPECT_CONFIGURE_FAILURE=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/fri_project/run.cmake)
set_tests_properties(fri_with_fri_on_without_sdk_fails PROPERTIES LABELS build)
