find_package(doctest REQUIRED)

# The independent references (orocos-KDL, kdl_parser with urdfdom, NLopt) are host packages the
# cross build (port/toolchains/) does without: with this option OFF, every test that does not
# need them still builds and runs. The benchmarks compare against KDL, so they need it too.
# (HITFLUX_TEST_REFERENCES: cmake/hitfluxOptions.cmake.)
if(HITFLUX_TEST_REFERENCES OR HITFLUX_BUILD_BENCHMARKS)
  include(${PROJECT_SOURCE_DIR}/test/support/kdl.cmake)
  target_link_libraries(hitflux_kdl_reference PRIVATE hitflux_warnings)
endif()

set(HITFLUX_TEST_SCRATCH_DIR ${CMAKE_CURRENT_BINARY_DIR}/scratch)
file(MAKE_DIRECTORY ${HITFLUX_TEST_SCRATCH_DIR})

add_library(hitflux_test_main OBJECT main.cpp)
target_link_libraries(hitflux_test_main PUBLIC doctest::doctest)

# The counting global operator new of the no-allocation tests (one per executable).
add_library(hitflux_test_allocation_counter OBJECT support/allocation_counter.cpp)
target_include_directories(hitflux_test_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitflux_test_allocation_counter PRIVATE hitflux_warnings)

# hitflux_add_test(executable sources...): a doctest executable with one ctest entry per source
# file that holds test cases (doctest's --source-file filter), so that `ctest -j` can spread an
# executable's files over the cores. The entry is named after the executable when it has one such
# file, <executable>:<file name without .cpp> otherwise. Each entry fails when its filter selects
# no test case. Labels: unit (test/), integration (test/port/), sim (test/sim/) by default;
# set_tests_properties on an entry replaces them. The other labels: browser (the viewer in
# Chromium), build (configures or builds a project, or runs the generator), slow (many simulated
# hits, a project build, real time); `ctest -LE slow` is the quick loop.
set(HITFLUX_TEST_LABELS_test unit)
set(HITFLUX_TEST_LABELS_port integration)
set(HITFLUX_TEST_LABELS_sim sim)
function(hitflux_add_test name)
  add_executable(${name} ${ARGN} $<TARGET_OBJECTS:hitflux_test_main>)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    HITFLUX_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    HITFLUX_ROBOTS_DIR="${PROJECT_SOURCE_DIR}/codegen/robots"
    HITFLUX_GENERATED_DIR="${PROJECT_SOURCE_DIR}/generated"
    HITFLUX_TEST_SCRATCH_DIR="${HITFLUX_TEST_SCRATCH_DIR}")
  target_link_libraries(${name} PRIVATE doctest::doctest hitflux_warnings)
  set(files)
  foreach(source IN LISTS ARGN)
    file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/${source} cases REGEX "^[ \t]*TEST_CASE")
    if(cases)
      list(APPEND files ${source})
    endif()
  endforeach()
  if(NOT files)
    message(FATAL_ERROR "hitflux_add_test(${name}): no source file holds a TEST_CASE")
  endif()
  list(LENGTH files count)
  get_filename_component(group ${CMAKE_CURRENT_SOURCE_DIR} NAME)
  foreach(source IN LISTS files)
    get_filename_component(stem ${source} NAME_WE)
    if(count EQUAL 1)
      set(entry ${name})
    else()
      set(entry ${name}:${stem})
    endif()
    get_filename_component(file_name ${source} NAME)
    add_test(NAME ${entry} COMMAND ${name} --source-file=*/${file_name})
    set_tests_properties(${entry} PROPERTIES LABELS "${HITFLUX_TEST_LABELS_${group}}"
                         FAIL_REGULAR_EXPRESSION "test cases: +0 \\|")
  endforeach()
endfunction()

# Model layer and controller: finite differences, properties, status handling.
hitflux_add_test(test_model test_derivatives.cpp test_model_status.cpp test_inertia_metrics.cpp
                 test_effective_mass.cpp test_flux_ds.cpp test_box_qp.cpp test_redundancy.cpp
                 test_inertia_qp.cpp test_hitting_controller.cpp test_face_alignment.cpp
                 test_motion_limits.cpp test_sin_cos.cpp)
target_link_libraries(test_model PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_testarm6)

# Multiversioned generated code against a baseline-only copy of it, bitwise. Only where the
# generated models are multiversioned: elsewhere both sides would be the same plain code.
if(HITFLUX_HAVE_TARGET_CLONES)
  hitflux_add_test(test_versions test_versions.cpp support/baseline_models.cpp)
  target_link_libraries(test_versions PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet
                        hitflux_testarm6)
endif()

# No heap on the model path (own executable: it replaces the global operator new).
hitflux_add_test(test_no_alloc test_no_alloc.cpp)
target_link_libraries(test_no_alloc PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet hitflux_testarm6
                      hitflux_test_allocation_counter)

if(HITFLUX_TEST_REFERENCES)
  # Model layer against orocos-KDL, and the KDL reference itself.
  hitflux_add_test(test_model_kdl test_kdl_agreement.cpp test_effective_mass_kdl.cpp
                   test_kdl_reference.cpp)
  target_link_libraries(test_model_kdl PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet
                        hitflux_testarm6 hitflux_kdl_reference)

  # NLopt (test-only reference optimiser for q_m).
  find_path(HITFLUX_NLOPT_INCLUDE_DIR nlopt.hpp REQUIRED)
  find_library(HITFLUX_NLOPT_CXX_LIBRARY nlopt_cxx REQUIRED)
  hitflux_add_test(test_manipulability test_manipulability.cpp)
  target_include_directories(test_manipulability SYSTEM PRIVATE ${HITFLUX_NLOPT_INCLUDE_DIR})
  target_link_libraries(test_manipulability PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet
                        hitflux_testarm6 hitflux_kdl_reference ${HITFLUX_NLOPT_CXX_LIBRARY})
endif()

if(HITFLUX_BUILD_CODEGEN)
  hitflux_add_test(test_codegen test_urdf_chain.cpp test_symbolic.cpp test_codegen_cli.cpp)
  target_link_libraries(test_codegen PRIVATE hitflux_codegen)
  target_compile_definitions(test_codegen PRIVATE HITFLUX_CODEGEN_EXE="$<TARGET_FILE:hitflux-codegen>"
                             HITFLUX_FUZZ_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz")
  add_dependencies(test_codegen hitflux-codegen)
  add_test(NAME drift_check_detects_hand_edit
           COMMAND ${CMAKE_COMMAND} -DCODEGEN=$<TARGET_FILE:hitflux-codegen>
                   -DROBOTS=${PROJECT_SOURCE_DIR}/codegen/robots -DGENERATED=${PROJECT_SOURCE_DIR}/generated
                   -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/drift -DDRIFT_SCRIPT=${HITFLUX_DRIFT_SCRIPT}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/drift_detects_edit.cmake)
  set_tests_properties(drift_check_detects_hand_edit PROPERTIES LABELS build)
endif()

# Installs the build and configures a separate project against it with the host's tools.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME find_package_consumer
           COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DSANITIZE=${HITFLUX_SANITIZE}
                   -DSCRATCH=${HITFLUX_TEST_SCRATCH_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
  set_tests_properties(find_package_consumer PROPERTIES LABELS "build;slow")
endif()

# Every field of the user-facing configuration structs is documented on its docs page.
set(_documented_structs
    "include/hitflux/hitting_controller.hpp|HittingControllerConfig|docs/controller.md|"
    "include/hitflux/inertia_qp.hpp|InertiaQpWeights|docs/controller.md|qp_weights."
    "include/hitflux/feasibility.hpp|FeasibilityOptions|docs/planning.md|"
    "include/hitflux/hit_plan.hpp|PlacementPlanOptions|docs/planning.md|"
    "port/include/hitflux/port/safety_guard.hpp|GuardConfig|docs/port.md|"
    "port/include/hitflux/port/controller_cycle.hpp|ControllerCycleConfig|docs/port.md|"
    "port/include/hitflux/port/rt_runner.hpp|RtOptions|docs/port.md|"
    "port/include/hitflux/port/emulator.hpp|EmulatorConfig|docs/port.md|")
foreach(_entry IN LISTS _documented_structs)
  string(REPLACE "|" ";" _parts "${_entry}")
  list(GET _parts 0 _header)
  list(GET _parts 1 _struct)
  list(GET _parts 2 _doc)
  list(LENGTH _parts _count)
  set(_prefix "")
  if(_count GREATER 3)
    list(GET _parts 3 _prefix)
  endif()
  add_test(NAME docs_document_${_struct}
           COMMAND ${CMAKE_COMMAND} -DHEADER=${PROJECT_SOURCE_DIR}/${_header} -DSTRUCT=${_struct}
                   -DDOC=${PROJECT_SOURCE_DIR}/${_doc} -DPREFIX=${_prefix}
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/fields_documented.cmake)
  set_tests_properties(docs_document_${_struct} PROPERTIES LABELS unit)
endforeach()
# The check itself fails, naming the fields, on a page that documents none of them.
add_test(NAME docs_check_names_undocumented_fields
         COMMAND ${CMAKE_COMMAND} -DHEADER=${PROJECT_SOURCE_DIR}/include/hitflux/hitting_controller.hpp
                 -DSTRUCT=HittingControllerConfig -DDOC=${PROJECT_SOURCE_DIR}/LICENSE
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/fields_documented.cmake)
set_tests_properties(docs_check_names_undocumented_fields PROPERTIES LABELS unit
  PASS_REGULAR_EXPRESSION "does not document HittingControllerConfig's mode,")

if(NOT CMAKE_CROSSCOMPILING AND HITFLUX_BUILD_CODEGEN AND CMAKE_SYSTEM_PROCESSOR STREQUAL "x86_64")
  add_subdirectory(package)  # the installed package's refusals
endif()
if(HITFLUX_BUILD_PORT)
  add_subdirectory(port)
endif()
add_subdirectory(fuzz)
if(HITFLUX_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(HITFLUX_BUILD_SIM)
  add_subdirectory(sim)
endif()

# --- Placement physics and online calibration ---
# Object motion after impact, its inversion, hit geometry, and the log-normal calibration of the
# placement gain against closed forms and a synthetic noisy plant.
hitflux_add_test(test_placement test_placement.cpp)
target_link_libraries(test_placement PRIVATE hitflux hitflux_test_allocation_counter)
if(HITFLUX_TEST_REFERENCES)
  # The recursive calibration against NLopt's batch minimiser (HITFLUX_NLOPT_* found above).
  hitflux_add_test(test_calibration_nlopt test_calibration_nlopt.cpp)
  target_include_directories(test_calibration_nlopt SYSTEM PRIVATE ${HITFLUX_NLOPT_INCLUDE_DIR})
  target_link_libraries(test_calibration_nlopt PRIVATE hitflux ${HITFLUX_NLOPT_CXX_LIBRARY})
endif()

# --- Hit feasibility (speed LP, max flux, self-motion sampling) ---
hitflux_add_test(test_feasibility test_feasibility.cpp)
# test_feasibility reads its 10,000-seed random IK reference from
# test/data/feasibility_reference_iiwa14_pybullet.csv. After a change to the model, the IK or the
# case, recompute it (opt-in, 0.2 s in a Release build) and commit the file:
#   cmake --build build --target hitflux_feasibility_reference
add_executable(hitflux-feasibility-reference EXCLUDE_FROM_ALL feasibility_reference.cpp)
target_include_directories(hitflux-feasibility-reference PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hitflux-feasibility-reference PRIVATE hitflux_iiwa14_pybullet
                      hitflux_warnings)
add_custom_target(hitflux_feasibility_reference
  COMMAND hitflux-feasibility-reference
          ${CMAKE_CURRENT_SOURCE_DIR}/data/feasibility_reference_iiwa14_pybullet.csv
  COMMENT "Recomputing test/data/feasibility_reference_iiwa14_pybullet.csv (10,000 IK seeds)"
  VERBATIM)
hitflux_add_test(test_feasibility_no_alloc test_feasibility_no_alloc.cpp)
target_link_libraries(test_feasibility PRIVATE hitflux_iiwa7 hitflux_iiwa14_pybullet)
target_link_libraries(test_feasibility_no_alloc PRIVATE hitflux_iiwa14_pybullet
                      hitflux_test_allocation_counter)

# --- Planning one placing hit (hit_plan.hpp) ---
hitflux_add_test(test_hit_plan test_hit_plan.cpp)
target_link_libraries(test_hit_plan PRIVATE hitflux_iiwa7)
