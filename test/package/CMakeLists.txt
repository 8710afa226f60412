# The installed package's refusals: each case configures a tiny user project against an install
# of this build (no C++ is compiled: the generator's failures stop the build before) and checks
# the message. About 2 s per case. Then a minimal configure of the source tree.
set(package_scratch ${HITFLUX_TEST_SCRATCH_DIR}/package)
set(package_prefix ${package_scratch}/prefix)
add_test(NAME package_install
         COMMAND ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${package_prefix})
set_tests_properties(package_install PROPERTIES FIXTURES_SETUP hitflux_package LABELS build)

function(hitflux_package_case name stage expect)
  add_test(NAME package_${name}
           COMMAND ${CMAKE_COMMAND} -DCASE=${name} -DSTAGE=${stage} -DEXPECT=${expect}
                   -DPREFIX=${package_prefix}
                   -DURDF=${PROJECT_SOURCE_DIR}/examples/new_robot/hoop7.urdf
                   -DSCRATCH=${package_scratch}/${name} -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_case.cmake)
  set_tests_properties(package_${name} PROPERTIES FIXTURES_REQUIRED hitflux_package LABELS build)
endfunction()

hitflux_package_case(missing_urdf configure
  "hitflux_add_robot\\(arm\\): URDF file '[^']*no_such_arm.urdf' does not exist")
hitflux_package_case(missing_config configure
  "hitflux_add_robot\\(arm\\): config file '[^']*no_such_arm.codegen' does not exist")
hitflux_package_case(short_tool_offset configure
  "hitflux_add_robot\\(arm\\): TOOL_XYZ takes 3 numbers, got 2")
hitflux_package_case(bad_name configure
  "hitflux_add_robot\\(my-arm\\): the name must be a C\\+\\+ identifier")
hitflux_package_case(unknown_link build
  "hitflux_add_robot\\(arm\\): hitflux-codegen failed on .*tip link 'no_such_link' not found")
hitflux_package_case(bad_config build
  "hitflux_add_robot\\(arm\\): hitflux-codegen failed on .*arm.codegen' line 3: unknown key 'tool_xyzz'")
hitflux_package_case(wrong_processor configure
  "the hitflux package at .* was built for Linux x86_64 .* but this project builds for Linux aarch64")
hitflux_package_case(cross_without_host_generator configure
  "this is a cross build \\(for aarch64\\), so the generator must be one built for the build machine: set HITFLUX_HOST_PREFIX")
hitflux_package_case(regenerate regenerate "")

# A plain configure of this source tree on a machine with only Eigen and urdfdom (the other
# packages hidden from find_package and pkg-config), and the refusal when a part needing a hidden
# package is asked for.
foreach(case plain tests_asked)
  add_test(NAME configure_with_only_eigen_and_urdfdom_${case}
           COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DCASE=${case}
                   -DSCRATCH=${package_scratch}/only_eigen_and_urdfdom_${case}
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/only_eigen_and_urdfdom.cmake)
  set_tests_properties(configure_with_only_eigen_and_urdfdom_${case} PROPERTIES LABELS build)
endforeach()
