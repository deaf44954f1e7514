cmake_minimum_required(VERSION 3.16)
project(bodyguards)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(catkin REQUIRED COMPONENTS
  roscpp rospy nodelet pluginlib std_msgs nav_msgs geometry_msgs visualization_msgs
  message_generation)
find_package(ompl REQUIRED)
# pybind11 under catkin: find the interpreter and headers first, as pybind11 expects.
find_package(Python3 REQUIRED COMPONENTS Interpreter Development)
find_package(pybind11 REQUIRED)

catkin_python_setup()

add_message_files(FILES Adversary.msg Appointment.msg AdversaryArray.msg CommEvent.msg Frontier.msg FrontierArray.msg
  RobotPlan.msg InfoPacket.msg LinkState.msg LinkCounts.msg FailedRobots.msg PlanningTimes.msg)
add_service_files(FILES PlanPath.srv GetFrontiers.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs nav_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES bodyguards_core
  CATKIN_DEPENDS roscpp rospy nodelet pluginlib std_msgs nav_msgs geometry_msgs
                 visualization_msgs message_runtime
  DEPENDS OMPL
)
include_directories(include ${catkin_INCLUDE_DIRS})

# ---- ROS-free grid core ------------------------------------------------------
add_library(bodyguards_core STATIC
  src/core/grid.cpp
  src/core/frontiers.cpp
  src/core/distance.cpp
  src/core/visibility.cpp
  src/core/risk.cpp
  src/core/simplify.cpp
  src/core/holes.cpp
)
# Linked into the Python extension, so it must be position independent.
set_target_properties(bodyguards_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(bodyguards_core PUBLIC include)
target_include_directories(bodyguards_core SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
target_link_libraries(bodyguards_core PRIVATE ${OMPL_LIBRARIES})
target_compile_options(bodyguards_core PRIVATE -Wall -Wextra -Wpedantic)

# ---- Python binding: bodyguards._core ----------------------------------------
pybind11_add_module(_core src/bindings/core_module.cpp src/bindings/py_arrays.cpp src/bindings/risk_bindings.cpp)
target_link_libraries(_core PRIVATE bodyguards_core)
target_compile_options(_core PRIVATE -Wall -Wextra)
# Next to catkin's devel-space package shim, so `import bodyguards._core` works from
# the venv and from sourced ROS shells alike.
set_target_properties(_core PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${CATKIN_DEVEL_PREFIX}/${CATKIN_PACKAGE_PYTHON_DESTINATION})

# ---- ROS side: message conversions, grid planner nodelet and node ------------
add_library(bodyguards_ros
  src/ros/grid_conversions.cpp
  src/ros/grid_planner.cpp
)
target_link_libraries(bodyguards_ros bodyguards_core ${catkin_LIBRARIES})
add_dependencies(bodyguards_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_compile_options(bodyguards_ros PRIVATE -Wall -Wextra -Wpedantic)

add_library(bodyguards_nodelets src/ros/grid_planner_nodelet.cpp)
target_link_libraries(bodyguards_nodelets bodyguards_ros ${catkin_LIBRARIES})
target_compile_options(bodyguards_nodelets PRIVATE -Wall -Wextra -Wpedantic)

add_executable(grid_planner_node src/ros/grid_planner_node.cpp)
target_link_libraries(grid_planner_node bodyguards_ros ${catkin_LIBRARIES})
target_compile_options(grid_planner_node PRIVATE -Wall -Wextra -Wpedantic)

# ---- install -----------------------------------------------------------------
install(TARGETS bodyguards_core
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
#catkin_lint: ignore_once undefined_target
install(TARGETS _core LIBRARY DESTINATION ${CATKIN_PACKAGE_PYTHON_DESTINATION})
install(TARGETS bodyguards_ros bodyguards_nodelets
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS grid_planner_node RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES nodelet_plugins.xml DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})
install(DIRECTORY launch worlds config DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
# rospy nodes: entry points that re-execute in the project's venv (bodyguards.ros.entry).
catkin_install_python(PROGRAMS scripts/robot_node scripts/operator_node scripts/comm_relay scripts/sim_node
  scripts/stage_sim scripts/mapper_node scripts/navigator_node scripts/rviz_launcher scripts/field_link
  DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- tests -------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(core_test
    test/core/frontiers_test.cpp
    test/core/distance_test.cpp
    test/core/visibility_test.cpp
    test/core/risk_test.cpp
    test/core/simplify_test.cpp
    test/core/holes_test.cpp
  )
  target_link_libraries(core_test bodyguards_core ${GTEST_MAIN_LIBRARIES})
  catkin_add_gtest(grid_conversions_test test/ros/grid_conversions_test.cpp)
  target_link_libraries(grid_conversions_test bodyguards_ros ${catkin_LIBRARIES} ${GTEST_MAIN_LIBRARIES})
endif()
