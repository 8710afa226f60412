# The simulator's physics validation, scenario files and an end-to-end hit.
if(NOT TARGET hitflux_sim)
  return()  # HITFLUX_BUILD_SIM=OFF
endif()
hitflux_add_test(test_sim test_sim_physics.cpp test_sim_scenario.cpp test_sim_hit.cpp
                 test_sim_experiments.cpp test_sim_place.cpp test_sim_replay.cpp staged_data.cpp)
target_link_libraries(test_sim PRIVATE hitflux_sim)
target_compile_definitions(test_sim PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}"
                           HITFLUX_SIM_DATA_BUILD="${HITFLUX_SIM_DATA_BUILD}")
# slow: the paper's experiments (short versions) and the placement loops, many simulated hits each.
set_tests_properties(test_sim:test_sim_experiments test_sim:test_sim_place PROPERTIES
                     LABELS "sim;slow")

# The hit through the robot link on a virtual clock (deterministic, in one process).
hitflux_add_test(test_sim_link test_sim_link.cpp)
target_link_libraries(test_sim_link PRIVATE hitflux_sim hitflux_iiwa7)
target_compile_definitions(test_sim_link PRIVATE HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")

# The same in real time: two processes (fork) over loopback UDP, alone on the machine's cores;
# prints the latency figures.
hitflux_add_test(test_sim_link_realtime test_sim_link_realtime.cpp)
target_link_libraries(test_sim_link_realtime PRIVATE hitflux_sim hitflux_iiwa7)
target_compile_definitions(test_sim_link_realtime PRIVATE
                           HITFLUX_SIM_SCENARIO_DIR="${HITFLUX_SIM_SCENARIO_DIR}")
set_tests_properties(test_sim_link_realtime PROPERTIES LABELS "sim;slow" RUN_SERIAL TRUE)

# --- hitflux-plan smoke tests (exit status, output files, error messages) ---
add_test(NAME hitflux_plan_feasibility
         COMMAND hitflux-plan feasibility --robot iiwa14_pybullet --seeds 5
                 --output ${HITFLUX_TEST_SCRATCH_DIR}/plan)
set_tests_properties(hitflux_plan_feasibility PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "seeds reaching x\\* \\| [1-5] of 5.*wrote .*feasibility.csv")
add_test(NAME hitflux_plan_map
         COMMAND hitflux-plan map --seeds 2 --x 0.4,0.6,2 --y 0,0.2,2
                 --output ${HITFLUX_TEST_SCRATCH_DIR}/plan_map)
set_tests_properties(hitflux_plan_map PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "[1-4] of 4 hit points reachable.*wrote .*map.csv")
add_test(NAME hitflux_plan_square
         COMMAND hitflux-plan square --seeds 3 --output ${HITFLUX_TEST_SCRATCH_DIR}/plan_square)
set_tests_properties(hitflux_plan_square PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "square / free max flux over the [0-9]+ points reachable both ways: mean 0\\.[0-9]+.*wrote .*square.csv")
add_test(NAME hitflux_plan_square_rejects_zero_face COMMAND hitflux-plan square --face-axis 0,0,0)
set_tests_properties(hitflux_plan_square_rejects_zero_face PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "FeasibilityOptions.face_axis = 0: must be non-zero")
add_test(NAME hitflux_plan_rejects_bad_mass COMMAND hitflux-plan feasibility --mass -2)
set_tests_properties(hitflux_plan_rejects_bad_mass PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "object mass -2 kg must be finite and >= 0")
add_test(NAME hitflux_plan_place COMMAND hitflux-plan place --seeds 30
         --output ${HITFLUX_TEST_SCRATCH_DIR}/place)
set_tests_properties(hitflux_plan_place PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "placement error \\(m\\) \\| 0\\.0[0-2].*wrote .*place_trajectory.csv")
add_test(NAME hitflux_plan_place_flat COMMAND hitflux-plan place --seeds 30
         --scenario ${PROJECT_SOURCE_DIR}/sim/scenarios/place_flat.toml
         --output ${HITFLUX_TEST_SCRATCH_DIR}/place_flat)
set_tests_properties(hitflux_plan_place_flat PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "face angle to h at contact \\(deg\\) \\| 0\\.0[0-9]+ \\|.*/ 1 \\|.*placement error \\(m\\) \\| 0\\.00[0-4]")
add_test(NAME hitflux_plan_place_out_of_reach COMMAND hitflux-plan place --target 3.6,0.6 --seeds 30)
set_tests_properties(hitflux_plan_place_out_of_reach PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "needs flux [0-9.]+ m/s, but at most [0-9.]+ m/s is achievable")
add_test(NAME hitflux_plan_calibrate COMMAND hitflux-plan calibrate --targets 2 --hits 3 --seeds 30
         --output ${HITFLUX_TEST_SCRATCH_DIR}/calibrate)
set_tests_properties(hitflux_plan_calibrate PROPERTIES LABELS "sim;slow"
                     PASS_REGULAR_EXPRESSION "\\| 3 \\| 2 \\| 0\\.0[0-2][0-9]* \\|.*wrote .*calibrate_hits.csv")

# --- Replays and the offline viewer in a real browser (Debian chromium, playwright-core
# from viewer/package-lock.json; built only with npm) ---
find_program(HITFLUX_NODE node)
if(HITFLUX_VIEWER_PACKAGES AND HITFLUX_NODE)
  set(HITFLUX_VIEWER_SCRATCH ${HITFLUX_TEST_SCRATCH_DIR}/viewer)
  # The hit demo's replay and page: no console errors, every link drawn, the box at its recorded
  # position on the impact frame, a non-blank screenshot.
  add_test(NAME hitflux_viewer_browser_hit
           COMMAND sh -c "$<TARGET_FILE:hitflux-sim> hit --output ${HITFLUX_VIEWER_SCRATCH}/iiwa7 > /dev/null && ${HITFLUX_NODE} ${HITFLUX_VIEWER_BUILD}/test/browser_test.mjs ${HITFLUX_VIEWER_SCRATCH}/iiwa7/hit_viewer.html ${HITFLUX_VIEWER_SCRATCH}/iiwa7/hit.replay.json ${HITFLUX_VIEWER_SCRATCH}/iiwa7/impact.png")
  set_tests_properties(hitflux_viewer_browser_hit PROPERTIES
                       PASS_REGULAR_EXPRESSION "browser test passed: 1 replay"
                       LABELS "browser;slow" RUN_SERIAL TRUE)
  # Side by side: iiwa7 against iiwa14_pybullet, through `hitflux-sim view`.
  add_test(NAME hitflux_viewer_browser_side_by_side
           COMMAND sh -c "$<TARGET_FILE:hitflux-sim> hit --scenario ${HITFLUX_SIM_SCENARIO_DIR}/hit_iiwa14_pybullet.toml --output ${HITFLUX_VIEWER_SCRATCH}/iiwa14 > /dev/null && $<TARGET_FILE:hitflux-sim> view ${HITFLUX_VIEWER_SCRATCH}/iiwa7/hit.replay.json ${HITFLUX_VIEWER_SCRATCH}/iiwa14/hit.replay.json --output ${HITFLUX_VIEWER_SCRATCH}/pair.html && ${HITFLUX_NODE} ${HITFLUX_VIEWER_BUILD}/test/browser_test.mjs ${HITFLUX_VIEWER_SCRATCH}/pair.html ${HITFLUX_VIEWER_SCRATCH}/iiwa7/hit.replay.json ${HITFLUX_VIEWER_SCRATCH}/iiwa14/hit.replay.json ${HITFLUX_VIEWER_SCRATCH}/pair.png")
  set_tests_properties(hitflux_viewer_browser_side_by_side PROPERTIES
                       PASS_REGULAR_EXPRESSION "browser test passed: 2 replay"
                       DEPENDS hitflux_viewer_browser_hit LABELS "browser;slow" RUN_SERIAL TRUE)
endif()
add_test(NAME hitflux_view_rejects_other_files
         COMMAND hitflux-sim view ${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists.txt)
set_tests_properties(hitflux_view_rejects_other_files PROPERTIES LABELS sim
                     PASS_REGULAR_EXPRESSION "is not a hitflux replay file")

# An installed prefix copied elsewhere runs without the source and build trees (viewer included).
# Not in sanitizer builds: their binaries carry source paths for the sanitizers' reports.
if(HITFLUX_VIEWER_PACKAGES AND NOT HITFLUX_SANITIZE)
add_test(NAME hitflux_sim_relocated_install
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/relocated
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/relocated_install.cmake)
set_tests_properties(hitflux_sim_relocated_install PROPERTIES LABELS "build;slow"
                     PASS_REGULAR_EXPRESSION "relocated install: hit, place and both missing-file errors as expected")
endif()
