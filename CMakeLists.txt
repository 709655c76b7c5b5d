cmake_minimum_required(VERSION 3.16)
project(ceiling_lamp_nav)

# ---------------------------------------------------------------------------------------------
# Build layout (README, "Architecture"). Every target is listed here with what it links:
#   core libraries (no ROS), one per area: src/<area>/ + include/ceiling_lamp_nav/<area>/
#     geometry config capture vision map control navigation localization sim eval
#   ROS libraries: ros_conversions (message conversions, map markers), nodelets (the *Ros
#     classes and nodelets: the plugin library), bag (recorder, replayer, trajectories, collector)
#   src/tools/ master-free command-line tools, src/nodes/ ROS nodes of launch files and tests,
#   bench/ Google Benchmark programs, test/ unit, rostests and bag regressions.
# Core libraries see only their own headers, Eigen, OpenCV, ViSP and yaml-cpp (never the ROS
# include directories); test/lint/core_without_ros.sh keeps ROS headers out of the core sources.
# ---------------------------------------------------------------------------------------------

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
# -O2 -g is RelWithDebInfo's default; the per-frame path wants -O3 and the host's SIMD width is
# not assumed (the robot's CPU may be older than the build machine).
set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O3 -g -DNDEBUG")
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Sanitizer and fuzzing builds, each in its own build directory (doc/testing.md, "Sanitizers and
# fuzzing"): CLN_SANITIZE (scripts/test.sh --sanitize, build-sanitize) instruments every target
# with AddressSanitizer + UndefinedBehaviorSanitizer; CLN_FUZZ (clang, scripts/fuzz.sh,
# build-fuzz) adds libFuzzer's coverage and builds the fuzz/ targets. A report aborts the process.
option(CLN_SANITIZE "AddressSanitizer + UndefinedBehaviorSanitizer on every target" OFF)
option(CLN_FUZZ "libFuzzer targets of fuzz/ (clang; implies the sanitizers)" OFF)
if(CLN_SANITIZE)
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O1 -g -DNDEBUG")  # the usual level for ASan: half the compile time of -O3
endif()
if(CLN_SANITIZE OR CLN_FUZZ)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(CLN_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

set(CLN_CATKIN_COMPONENTS
  roscpp nodelet pluginlib std_msgs sensor_msgs geometry_msgs nav_msgs visualization_msgs
  diagnostic_msgs diagnostic_updater dynamic_reconfigure image_transport camera_info_manager
  tf2 tf2_ros tf2_msgs rosbag topic_tools rosgraph_msgs actionlib actionlib_msgs tf2_geometry_msgs std_srvs)
find_package(catkin REQUIRED COMPONENTS ${CLN_CATKIN_COMPONENTS} message_generation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(VISP REQUIRED COMPONENTS visp_core visp_blob visp_me)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
# For catkin_package(DEPENDS): the <NAME>_INCLUDE_DIRS / <NAME>_LIBRARIES it exports downstream.
set(EIGEN3_INCLUDE_DIRS ${EIGEN3_INCLUDE_DIR})
set(YAML_CPP_INCLUDE_DIRS ${YAML_CPP_INCLUDE_DIR})

add_message_files(FILES Lamp.msg LampArray.msg GraphPosition.msg LocalizationStatus.msg BaseReference.msg
  BaseControllerStatus.msg
  DroppedFrame.msg)
add_service_files(FILES SetResolution.srv)
add_action_files(FILES Navigate.action)
generate_messages(DEPENDENCIES std_msgs geometry_msgs actionlib_msgs)
generate_dynamic_reconfigure_options(cfg/Vision.cfg)

set(CLN_CORE_LIBS geometry config capture vision calibration map control navigation localization sim eval)
set(CLN_ROS_LIBS ros_conversions nodelets bag)
set(CLN_EXPORTED_LIBS)
foreach(l ${CLN_CORE_LIBS} ${CLN_ROS_LIBS})
  list(APPEND CLN_EXPORTED_LIBS ${PROJECT_NAME}_${l})
endforeach()
catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${CLN_EXPORTED_LIBS}
  CATKIN_DEPENDS ${CLN_CATKIN_COMPONENTS} message_runtime
  DEPENDS OpenCV VISP EIGEN3 YAML_CPP)

# catkin puts the devel include directory (the generated message headers) on every target of the
# directory; only the ROS targets get it (cln_library(... ROS)), so the core cannot reach a message.
set_property(DIRECTORY PROPERTY INCLUDE_DIRECTORIES "")

set(CLN_WARNINGS -Wall -Wextra -Werror)
if(CLN_FUZZ OR CLN_SANITIZE)
  # not errors: clang warns where gcc does not, and gcc's flow warnings (maybe-uninitialized) give
  # false positives on instrumented code; the normal build keeps -Werror
  set(CLN_WARNINGS -Wall -Wextra)
endif()
set(CLN_GENERATED_INCLUDE ${CATKIN_DEVEL_PREFIX}/${CATKIN_GLOBAL_INCLUDE_DESTINATION})

# cln_library(<area> SOURCES ... [LINK ...] [ROS]): lib${PROJECT_NAME}_<area>.so. LINK names other
# areas (without the prefix) or third-party targets; ROS adds the catkin include dirs and libraries.
function(cln_library area)
  cmake_parse_arguments(A "ROS" "" "SOURCES;LINK" ${ARGN})
  set(lib ${PROJECT_NAME}_${area})
  add_library(${lib} SHARED ${A_SOURCES})
  target_compile_options(${lib} PRIVATE ${CLN_WARNINGS})
  target_include_directories(${lib} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>)
  target_include_directories(${lib} SYSTEM PUBLIC ${EIGEN3_INCLUDE_DIR})
  set(links)
  foreach(l ${A_LINK})
    if(l IN_LIST CLN_CORE_LIBS OR l IN_LIST CLN_ROS_LIBS)
      list(APPEND links ${PROJECT_NAME}_${l})
    else()
      list(APPEND links ${l})
    endif()
  endforeach()
  target_link_libraries(${lib} PUBLIC ${links})
  if(A_ROS)
    target_include_directories(${lib} SYSTEM PUBLIC ${catkin_INCLUDE_DIRS} ${CLN_GENERATED_INCLUDE})
    target_link_libraries(${lib} PUBLIC ${catkin_LIBRARIES})
    add_dependencies(${lib} ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
  endif()
  install(TARGETS ${lib}
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
endfunction()

# --- core libraries (no ROS) -----------------------------------------------------------------
add_library(cln_opencv INTERFACE)
target_include_directories(cln_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cln_opencv INTERFACE ${OpenCV_LIBS})
add_library(cln_visp INTERFACE)
target_include_directories(cln_visp SYSTEM INTERFACE ${VISP_INCLUDE_DIRS})
target_link_libraries(cln_visp INTERFACE ${VISP_LIBRARIES})
add_library(cln_yaml INTERFACE)
target_include_directories(cln_yaml SYSTEM INTERFACE ${YAML_CPP_INCLUDE_DIR})
target_link_libraries(cln_yaml INTERFACE yaml-cpp)

cln_library(geometry SOURCES src/geometry/angles.cpp src/geometry/pose2d.cpp)
# config: the package's text formats: the YAML reading layer, the parameter tables, JSON strings
cln_library(config SOURCES src/config/json.cpp src/config/param_table.cpp src/config/text_format.cpp src/config/yaml_reader.cpp
  LINK cln_yaml)
cln_library(capture
  SOURCES src/capture/capture_session.cpp src/capture/exposure_controller.cpp src/capture/pixel_format.cpp
          src/capture/v4l2_camera.cpp
          src/capture/v4l2_io.cpp src/capture/frame_age.cpp
  LINK cln_opencv)
cln_library(vision
  SOURCES src/vision/camera_model.cpp src/vision/lamp_detector.cpp src/vision/lamp_pipeline.cpp
          src/vision/lamp_tracker.cpp src/vision/lens_tables.cpp src/vision/reference_lenses.cpp
          src/vision/error_map.cpp
          src/vision/rectifier.cpp src/vision/image_motion.cpp src/vision/visp_camera_xml.cpp
          src/vision/run_components.cpp src/vision/shape_recovery.cpp src/vision/vision_params.cpp
          src/vision/visp_dot_tracker.cpp
  LINK geometry config capture cln_opencv cln_visp visp_blob)
# ViSP's remap is an OpenMP loop: the Rectifier sets its thread count (omp_set_num_threads).
find_package(OpenMP REQUIRED COMPONENTS CXX)
target_link_libraries(${PROJECT_NAME}_vision PRIVATE ${OpenMP_CXX_LIBRARIES})
# CLN_FORCE_SCALAR: the vision code without its SSE2 paths (src/vision/simd.h), the portable
# scalar code an ARM robot computer runs; the tests run both anyway (test/tests.cmake).
option(CLN_FORCE_SCALAR "vision: use the portable scalar code instead of SSE2" OFF)
if(CLN_FORCE_SCALAR)
  target_compile_definitions(${PROJECT_NAME}_vision PRIVATE CLN_FORCE_SCALAR=1)
endif()
# calibration: the paper's grid calibration (III-A): grid nodes, ideal image, error matrix E,
# plumb_bob and ViSP fits of the same nodes, synthetic grid images for the tests
cln_library(calibration
  SOURCES src/calibration/grid_calibration.cpp src/calibration/grid_detection.cpp src/calibration/grid_synth.cpp
          src/calibration/visp_calibration.cpp src/calibration/grid_detection_me.cpp
  LINK geometry config vision cln_opencv cln_visp visp_vision visp_me)
cln_library(map
  SOURCES src/map/map_derived.cpp src/map/map_planner.cpp src/map/map_queries.cpp src/map/topological_map.cpp
  LINK geometry config)
cln_library(control
  SOURCES src/control/base_supervisor.cpp src/control/path_tracker.cpp src/control/unicycle_control.cpp
          src/control/wheel_odometry.cpp src/control/joint_state_check.cpp
  LINK geometry)
# navigation: mission plan on the graph, hop-by-hop trajectory, obstacles, speed limit, parameters
cln_library(navigation
  SOURCES src/navigation/mission.cpp src/navigation/navigation_params.cpp src/navigation/obstacles.cpp
          src/navigation/speed_limit.cpp src/navigation/trajectory.cpp
  LINK geometry config map control)
cln_library(localization
  SOURCES src/localization/chi_square.cpp src/localization/global_localizer.cpp src/localization/lamp_association.cpp
          src/localization/error_budget.cpp src/localization/lamp_bias_states.cpp src/localization/lamp_geometry.cpp src/localization/lamp_localizer.cpp
          src/localization/localization_front_end.cpp src/localization/localization_health.cpp
          src/localization/localization_params.cpp src/localization/odometry_buffer.cpp
          src/localization/input_checks.cpp
  LINK geometry config map vision)
cln_library(sim
  SOURCES src/sim/base_model.cpp src/sim/camera_sim.cpp src/sim/ceiling_renderer.cpp src/sim/path_follower.cpp
          src/sim/random_world.cpp src/sim/scenario.cpp src/sim/simulator.cpp
  LINK geometry config vision map control)
cln_library(eval
  SOURCES src/eval/offline_run.cpp src/eval/parameter_docs.cpp src/eval/run_score.cpp src/eval/score_report.cpp
  LINK geometry config map control localization navigation sim vision)

# --- ROS libraries ----------------------------------------------------------------------------
cln_library(ros_conversions ROS
  SOURCES src/ros/conversions.cpp src/ros/map_markers.cpp src/ros/param_reader.cpp src/ros/sim_conversions.cpp
  LINK config capture vision map control sim)
# The one nodelet plugin library (nodelet_plugins.xml): the *Ros classes and their nodelets.
cln_library(nodelets ROS
  SOURCES src/ros/base_controller_nodelet.cpp src/ros/base_controller_ros.cpp
          src/ros/capture_nodelet.cpp src/ros/capture_ros.cpp src/ros/image_sequence_nodelet.cpp
          src/ros/image_sequence_ros.cpp src/ros/localization_nodelet.cpp src/ros/localization_ros.cpp
          src/ros/navigator_nodelet.cpp src/ros/navigator_ros.cpp
          src/ros/odometry_nodelet.cpp src/ros/odometry_ros.cpp src/ros/sim_nodelet.cpp src/ros/sim_ros.cpp
          src/ros/vision_nodelet.cpp src/ros/vision_ros.cpp
          src/ros/calibration_nodelet.cpp src/ros/calibration_ros.cpp
  LINK ros_conversions capture vision calibration map control localization navigation sim)
# Bags for tools and tests: the scenario recorder, the lock-step replayer, reading trajectories
# back, and the live collector of a run's outputs.
cln_library(bag ROS
  SOURCES src/bag/bag_replayer.cpp src/bag/bag_trajectories.cpp src/bag/run_collector.cpp src/bag/scenario_recorder.cpp
  LINK ros_conversions eval sim)
# the structural check of a bag file before rosbag reads it (ROS-free; fuzzed: fuzz/fuzz_bag.cpp)
target_sources(${PROJECT_NAME}_bag PRIVATE src/bag/bag_file_check.cpp)

# --- executables ------------------------------------------------------------------------------
# cln_executable(<name> <source> LINK ... [ROS]): installed to the package's bin directory.
function(cln_executable name source)
  cmake_parse_arguments(A "ROS" "" "LINK" ${ARGN})
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${CLN_WARNINGS})
  set(links)
  foreach(l ${A_LINK})
    list(APPEND links ${PROJECT_NAME}_${l})
  endforeach()
  target_link_libraries(${name} ${links})
  if(A_ROS)
    target_include_directories(${name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS} ${CLN_GENERATED_INCLUDE})
    target_link_libraries(${name} ${catkin_LIBRARIES})
    add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
  endif()
  install(TARGETS ${name} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endfunction()

# master-free command-line tools
cln_executable(calibrate_grid src/tools/calibrate_grid.cpp LINK calibration config)
cln_executable(check_map src/tools/check_map.cpp LINK map)
cln_executable(detect_lamps src/tools/detect_lamps.cpp LINK vision config)
cln_executable(detector_bias src/tools/detector_bias.cpp LINK eval)
cln_executable(localize_scenario src/tools/localize_scenario.cpp LINK eval)
cln_executable(random_world src/tools/random_world.cpp LINK sim)
cln_executable(render_scenario_frame src/tools/render_scenario_frame.cpp LINK sim config)
cln_executable(record_scenario src/tools/record_scenario.cpp LINK bag ROS)
cln_executable(score_run src/tools/score_run.cpp LINK bag eval ROS)
cln_executable(print_params src/tools/print_params.cpp LINK eval)
# ROS nodes of the launch files and tests
cln_executable(demo_monitor src/nodes/demo_monitor.cpp LINK bag eval ROS)
cln_executable(mission_runner src/nodes/mission_runner.cpp LINK bag eval map ROS)
cln_executable(lamp_printer src/nodes/lamp_printer.cpp ROS)
cln_executable(replay_player src/nodes/replay_player.cpp LINK bag ROS)

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(FILES bench/bench_nodelets.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/bench)
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch config maps rviz DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

# --- benchmarks -------------------------------------------------------------------------------------
# The OpenCV pipelines the vision benchmark and the accuracy test compare against (not installed).
add_library(${PROJECT_NAME}_opencv_baselines STATIC bench/opencv_baselines.cpp)
target_compile_options(${PROJECT_NAME}_opencv_baselines PRIVATE ${CLN_WARNINGS})
target_include_directories(${PROJECT_NAME}_opencv_baselines PUBLIC ${PROJECT_SOURCE_DIR}/bench)
target_link_libraries(${PROJECT_NAME}_opencv_baselines PUBLIC ${PROJECT_NAME}_vision)
set_target_properties(${PROJECT_NAME}_opencv_baselines PROPERTIES EXCLUDE_FROM_ALL TRUE)

if(CATKIN_ENABLE_TESTING)
  include(${PROJECT_SOURCE_DIR}/test/tests.cmake)
endif()
# libFuzzer targets (CLN_FUZZ) and the replay of their corpora as tests
include(${PROJECT_SOURCE_DIR}/fuzz/fuzz.cmake)

# The sanitizer build (CLN_SANITIZE; scripts/test.sh --sanitize): rostest starts nodelet managers
# and nodes from Debian's uninstrumented binaries (/usr/lib/nodelet/nodelet, rosout) that load the
# instrumented libraries, so the sanitizer runtimes are preloaded into every process of a rostest;
# `sanitize_unit` builds the unit tests only (what CI runs under the sanitizers).
if(CLN_SANITIZE AND CATKIN_ENABLE_TESTING)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE cln_asan_rt
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE cln_ubsan_rt
                  OUTPUT_STRIP_TRAILING_WHITESPACE)
  get_property(cln_all_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${cln_all_tests})
    if(t MATCHES "_rostest_")
      set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT "LD_PRELOAD=${cln_asan_rt} ${cln_ubsan_rt}")
    endif()
  endforeach()
  get_property(cln_all_targets DIRECTORY PROPERTY BUILDSYSTEM_TARGETS)
  set(cln_unit_targets)
  foreach(t ${cln_all_targets})
    if(t MATCHES "^test_" OR t MATCHES "^fuzz_replay_")
      list(APPEND cln_unit_targets ${t})
    endif()
  endforeach()
  add_custom_target(sanitize_unit DEPENDS ${cln_unit_targets})
endif()
