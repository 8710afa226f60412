# hitflux-codegen: URDF (urdfdom) -> generated/<robot>/{hitflux/robots/<robot>.hpp, <robot>.cpp}.
find_package(urdfdom REQUIRED)
find_package(console_bridge REQUIRED)
# TinyXML is the XML parser under Debian's urdfdom; the front end reads the raw
# document with it too, to name culprits urdfdom's own model cannot show
# (a link that is the child of two joints).
find_path(HITFLUX_TINYXML_INCLUDE_DIR tinyxml.h REQUIRED)
find_library(HITFLUX_TINYXML_LIBRARY tinyxml REQUIRED)

add_library(hitflux_codegen STATIC
  src/codegen_config.cpp
  src/emit.cpp
  src/sha256.cpp
  src/symbolic.cpp
  src/urdf_chain.cpp
  src/urdf_console_capture.cpp
  src/urdf_rigid_body.cpp)
target_include_directories(hitflux_codegen PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(hitflux_codegen SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS}
                           ${console_bridge_INCLUDE_DIRS}
                           ${HITFLUX_TINYXML_INCLUDE_DIR})
target_link_libraries(hitflux_codegen
  PUBLIC hitflux Eigen3::Eigen
  PRIVATE ${urdfdom_LIBRARIES} ${console_bridge_LIBRARIES} ${HITFLUX_TINYXML_LIBRARY}
          hitflux_warnings)
if(HITFLUX_FUZZ)
  # Coverage feedback for fuzz_urdf_front_end (test/fuzz).
  set_source_files_properties(src/urdf_chain.cpp src/urdf_rigid_body.cpp
                              src/urdf_console_capture.cpp PROPERTIES COMPILE_OPTIONS
                              -fsanitize=fuzzer-no-link)
endif()
# emit.cpp instantiates the symbolic algorithms for 1..12 joints; it runs once
# per robot, so optimised builds optimise it for build time rather than speed.
set_source_files_properties(src/emit.cpp PROPERTIES COMPILE_OPTIONS "$<$<NOT:$<CONFIG:Debug>>:-O1>")

add_executable(hitflux-codegen src/main.cpp)
target_link_libraries(hitflux-codegen PRIVATE hitflux_codegen hitflux_warnings)
set_target_properties(hitflux-codegen PROPERTIES EXPORT_NAME codegen)
install(TARGETS hitflux-codegen EXPORT hitfluxTargets)

# Drift check: every build regenerates each robot into the build tree and fails
# when the committed generated/<robot>/ files differ from the generator's output.
# The output is a function of the URDF and the config alone (the schedule and
# operand order come from the expression graph, not from the order in which
# the compiler evaluated operands), so the check runs with every compiler.
set(HITFLUX_DRIFT_SCRIPT ${CMAKE_CURRENT_SOURCE_DIR}/check_drift.cmake PARENT_SCOPE)
foreach(robot IN LISTS HITFLUX_ROBOTS)
  add_custom_target(hitflux_drift_${robot} ALL
    COMMAND ${CMAKE_COMMAND}
      -DCODEGEN=$<TARGET_FILE:hitflux-codegen>
      -DURDF=${PROJECT_SOURCE_DIR}/codegen/robots/${robot}.urdf
      -DCOMMITTED=${PROJECT_SOURCE_DIR}/generated/${robot}
      -DNAME=${robot}
      -DSCRATCH=${CMAKE_BINARY_DIR}/regenerated/${robot}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_drift.cmake
    DEPENDS hitflux-codegen
    COMMENT "Checking generated/${robot} against hitflux-codegen"
    VERBATIM)
endforeach()
