cmake_minimum_required(VERSION 3.16)
project(ceiling_lamp_nav)

# ---------------------------------------------------------------------------------------------
# Build layout (see README, "Architecture"):
#   src/<area>/*.cpp  -> one ROS-free core library per area, libceiling_lamp_nav_<area>.so
#   src/ros/*.cpp     -> the one nodelet plugin library (thin *Ros classes + nodelets)
#   src/tools/*.cpp   -> one command-line tool per file (detect_lamps, check_map, ...)
#   test/unit/test_<area>_*.cpp -> one gtest per file, linked with that area's library
#   test/ros/*.test   -> rostests (with test/ros/<name>.cpp as their gtest when present)
#   test/regression/*.test -> bag regression rostests
#   bench/bench_*.cpp -> Google Benchmark programs (smoke-run by ctest with a tiny min time)
# New files are picked up by re-running cmake (globs use CONFIGURE_DEPENDS).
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

set(CLN_CATKIN_COMPONENTS
  roscpp nodelet pluginlib std_msgs std_srvs sensor_msgs geometry_msgs nav_msgs
  visualization_msgs diagnostic_msgs diagnostic_updater dynamic_reconfigure image_transport
  cv_bridge camera_info_manager tf2 tf2_ros tf2_geometry_msgs rosbag)
find_package(catkin REQUIRED COMPONENTS ${CLN_CATKIN_COMPONENTS} message_generation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(VISP REQUIRED COMPONENTS visp_core)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)

add_message_files(FILES Lamp.msg LampArray.msg GraphPosition.msg LocalizationStatus.msg)
add_service_files(FILES SetResolution.srv)
generate_messages(DEPENDENCIES std_msgs)

file(GLOB CLN_CFG_FILES RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/cfg/*.cfg)
if(CLN_CFG_FILES)
  generate_dynamic_reconfigure_options(${CLN_CFG_FILES})
endif()

# Core areas in dependency order, each with the areas and third-party libraries it uses.
set(CLN_AREAS capture vision calibration map control sim localization navigation eval)
set(CLN_DEPS_capture     ${OpenCV_LIBS})
set(CLN_DEPS_vision      capture ${OpenCV_LIBS} ${VISP_LIBRARIES} yaml-cpp)
set(CLN_DEPS_calibration vision)
set(CLN_DEPS_map         yaml-cpp)
set(CLN_DEPS_control     map)
set(CLN_DEPS_sim         vision map control)
set(CLN_DEPS_localization map vision)
set(CLN_DEPS_navigation  map control localization)
set(CLN_DEPS_eval        map control sim localization vision)

set(CLN_CORE_LIBS)
foreach(area ${CLN_AREAS})
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${area}/*.cpp)
  if(_srcs)
    list(APPEND CLN_CORE_LIBS ${PROJECT_NAME}_${area})
  endif()
endforeach()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES ${CLN_CORE_LIBS} ${PROJECT_NAME}_nodelets
  CATKIN_DEPENDS ${CLN_CATKIN_COMPONENTS} message_runtime
  DEPENDS OpenCV VISP)

set(CLN_WARNINGS -Wall -Wextra -Werror)
include_directories(include ${catkin_INCLUDE_DIRS})
include_directories(SYSTEM ${OpenCV_INCLUDE_DIRS} ${VISP_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})

# --- core libraries (no ROS) -----------------------------------------------------------------
foreach(area ${CLN_AREAS})
  file(GLOB _srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${area}/*.cpp)
  if(NOT _srcs)
    continue()
  endif()
  set(_lib ${PROJECT_NAME}_${area})
  add_library(${_lib} SHARED ${_srcs})
  target_compile_options(${_lib} PRIVATE ${CLN_WARNINGS})
  set(_links)
  foreach(dep ${CLN_DEPS_${area}})
    if(TARGET ${PROJECT_NAME}_${dep})
      list(APPEND _links ${PROJECT_NAME}_${dep})
    elseif(NOT dep MATCHES "^(capture|vision|calibration|map|control|sim|localization|navigation|eval)$")
      list(APPEND _links ${dep})
    endif()
  endforeach()
  target_link_libraries(${_lib} PUBLIC ${_links})
  install(TARGETS ${_lib}
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
endforeach()

# --- the nodelet plugin library -----------------------------------------------------------------
file(GLOB CLN_ROS_SRCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ros/*.cpp)
if(CLN_ROS_SRCS)
  add_library(${PROJECT_NAME}_nodelets SHARED ${CLN_ROS_SRCS})
  target_compile_options(${PROJECT_NAME}_nodelets PRIVATE ${CLN_WARNINGS})
  target_link_libraries(${PROJECT_NAME}_nodelets ${CLN_CORE_LIBS} ${catkin_LIBRARIES})
  add_dependencies(${PROJECT_NAME}_nodelets ${PROJECT_NAME}_generate_messages_cpp ${PROJECT_NAME}_gencfg)
  install(TARGETS ${PROJECT_NAME}_nodelets
    ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
    RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION})
endif()

# --- command-line tools ---------------------------------------------------------------------------
file(GLOB CLN_TOOL_SRCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
foreach(src ${CLN_TOOL_SRCS})
  get_filename_component(tool ${src} NAME_WE)
  add_executable(${tool} ${src})
  target_compile_options(${tool} PRIVATE ${CLN_WARNINGS})
  target_link_libraries(${tool} ${CLN_CORE_LIBS} ${catkin_LIBRARIES})
  if(TARGET ${PROJECT_NAME}_nodelets)
    target_link_libraries(${tool} ${PROJECT_NAME}_nodelets)  # shared ROS helpers (bag writing, conversions)
  endif()
  add_dependencies(${tool} ${PROJECT_NAME}_generate_messages_cpp)
  install(TARGETS ${tool} RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endforeach()

# Python scripts (scripts/ holds set-up shell scripts, nodes/ the installed Python tools)
file(GLOB CLN_PY_NODES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/nodes/*)
if(CLN_PY_NODES)
  catkin_install_python(PROGRAMS ${CLN_PY_NODES} DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
endif()

install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
foreach(dir launch config maps rviz)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${dir} DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
  endif()
endforeach()

# --- tests ------------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  # gtests on the core: test/unit/test_<area>_<what>.cpp links libceiling_lamp_nav_<area>
  file(GLOB CLN_UNIT_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/unit/test_*.cpp)
  foreach(src ${CLN_UNIT_TESTS})
    get_filename_component(name ${src} NAME_WE)
    string(REGEX REPLACE "^test_([a-z]+)_.*$" "\\1" area ${name})
    catkin_add_gtest(${name} ${src} WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}/test)
    target_compile_options(${name} PRIVATE ${CLN_WARNINGS})
    target_compile_definitions(${name} PRIVATE CLN_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/test/data"
      CLN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    # a test file may define its own main(); otherwise gtest_main provides it
    file(STRINGS ${src} _has_main REGEX "int main\\(")
    if(NOT _has_main)
      target_link_libraries(${name} gtest_main)
    endif()
    if(TARGET ${PROJECT_NAME}_${area})
      target_link_libraries(${name} ${PROJECT_NAME}_${area})
    else()
      target_link_libraries(${name} ${CLN_CORE_LIBS})
    endif()
    # test/unit/test_<area>_ros_*.cpp test message builders of src/ros (still no roscore)
    if(name MATCHES "^test_[a-z]+_ros_" AND TARGET ${PROJECT_NAME}_nodelets)
      target_link_libraries(${name} ${PROJECT_NAME}_nodelets ${catkin_LIBRARIES})
    endif()
  endforeach()

  find_package(rostest REQUIRED)
  # rostests: test/ros/<name>.test, with test/ros/<name>.cpp as its gtest node when present
  file(GLOB CLN_ROS_TESTS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/*.test
                                            ${PROJECT_SOURCE_DIR}/test/regression/*.test)
  foreach(launch ${CLN_ROS_TESTS})
    get_filename_component(name ${launch} NAME_WE)
    get_filename_component(dir ${launch} DIRECTORY)
    if(EXISTS ${dir}/${name}.cpp)
      add_rostest_gtest(${name} ${launch} ${dir}/${name}.cpp)
      target_compile_options(${name} PRIVATE ${CLN_WARNINGS})
      target_link_libraries(${name} ${CLN_CORE_LIBS} ${catkin_LIBRARIES})
      add_dependencies(${name} ${PROJECT_NAME}_generate_messages_cpp)
      if(TARGET ${PROJECT_NAME}_nodelets)
        target_link_libraries(${name} ${PROJECT_NAME}_nodelets)
      endif()
    else()
      add_rostest(${launch})
    endif()
  endforeach()

  # Benchmarks: built with the tests, smoke-run so they cannot rot (figures: scripts/bench.sh)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    file(GLOB CLN_BENCHES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/bench_*.cpp)
    foreach(src ${CLN_BENCHES})
      get_filename_component(name ${src} NAME_WE)
      add_executable(${name} EXCLUDE_FROM_ALL ${src})
      target_compile_options(${name} PRIVATE ${CLN_WARNINGS})
      target_link_libraries(${name} ${CLN_CORE_LIBS} benchmark::benchmark pthread)
      if(name STREQUAL "bench_vision" AND TARGET visp_imgproc)
        # ViSP's connected components (vp::connectedComponents) for the comparison in the bench
        target_link_libraries(${name} visp_imgproc)
        target_compile_definitions(${name} PRIVATE CLN_HAVE_VISP_IMGPROC=1)
      endif()
      add_dependencies(tests ${name})
      add_test(NAME ${name}_smoke COMMAND ${name} --benchmark_min_time=0.001)
    endforeach()
  endif()
endif()
