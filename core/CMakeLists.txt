# libsemloc_core: the vocabulary every layer shares -- messages, angles and the
# equirectangular camera, geometry and the floor plan, occupancy grids and map_server
# I/O, datasets and log readers, RNG, CSV, stage timers, errors. Depends on nothing of ours.
add_library(semloc_core
  angles.cc
  carmen_log.cc
  columnar.cc
  csv.cc
  interrupt.cc
  output_files.cc
  dataset.cc
  equirect.cc
  geometry2d.cc
  image_read.cc
  map_io.cc
  occupancy_grid.cc
  read_ahead.cc
  rng.cc
  stage_timer.cc
)
add_library(semloc::core ALIAS semloc_core)
set_target_properties(semloc_core PROPERTIES EXPORT_NAME core)
target_compile_features(semloc_core PUBLIC cxx_std_20)
semloc_public_folder(semloc_core core)
semloc_warnings(semloc_core)
target_link_libraries(semloc_core
  PUBLIC Eigen3::Eigen opencv_core
  PUBLIC nlohmann_json::nlohmann_json  # core/json_int.h
  PRIVATE yaml-cpp ZLIB::ZLIB opencv_imgproc opencv_imgcodecs)
target_include_directories(semloc_core PUBLIC $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>)

# libsemloc_rosbag: ROS 1 bags in and out (core/rosbag/), with Debian 12's ROS 1 packages
# (scripts/bootstrap.sh). Their CMake configs need catkin / ament's Python at configure
# time, so the headers and libraries are found directly; ROS headers stay in this
# folder's .cc.
find_path(SEMLOC_ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(SEMLOC_PLUGINLIB_INCLUDE_DIR pluginlib/class_loader.hpp PATH_SUFFIXES pluginlib)
find_path(SEMLOC_CLASS_LOADER_INCLUDE_DIR class_loader/multi_library_class_loader.hpp PATH_SUFFIXES class_loader)
find_path(SEMLOC_RCPPUTILS_INCLUDE_DIR rcpputils/shared_library.hpp PATH_SUFFIXES rcpputils)
find_path(SEMLOC_RCUTILS_INCLUDE_DIR rcutils/shared_library.h PATH_SUFFIXES rcutils)
find_path(SEMLOC_AMENT_INDEX_INCLUDE_DIR ament_index_cpp/get_package_prefix.hpp PATH_SUFFIXES ament_index_cpp)
find_path(SEMLOC_ROS_MSGS_INCLUDE_DIR sensor_msgs/LaserScan.h)
find_path(SEMLOC_TF2_MSGS_INCLUDE_DIR tf2_msgs/TFMessage.h)
set(_semloc_ros_libraries "")
foreach(lib rosbag_storage rostime cpp_common roscpp_serialization console_bridge)
  find_library(SEMLOC_ROS_${lib} ${lib})
  list(APPEND _semloc_ros_libraries ${SEMLOC_ROS_${lib}})
endforeach()
foreach(v SEMLOC_ROSBAG_INCLUDE_DIR SEMLOC_PLUGINLIB_INCLUDE_DIR SEMLOC_CLASS_LOADER_INCLUDE_DIR SEMLOC_RCPPUTILS_INCLUDE_DIR
          SEMLOC_RCUTILS_INCLUDE_DIR SEMLOC_AMENT_INDEX_INCLUDE_DIR SEMLOC_ROS_MSGS_INCLUDE_DIR SEMLOC_TF2_MSGS_INCLUDE_DIR
          SEMLOC_ROS_rosbag_storage SEMLOC_ROS_rostime SEMLOC_ROS_cpp_common SEMLOC_ROS_roscpp_serialization
          SEMLOC_ROS_console_bridge)
  if(NOT ${v})
    message(FATAL_ERROR "${v} not found: install Debian's ROS 1 bag packages (scripts/bootstrap.sh: librosbag-storage-dev "
                        "libsensor-msgs-dev libnav-msgs-dev libtf2-msgs-dev libstd-msgs-dev)")
  endif()
endforeach()
add_library(semloc_rosbag rosbag/rosbag_io.cc rosbag/ros1_bag.cc)
semloc_warnings(semloc_rosbag)
target_include_directories(semloc_rosbag SYSTEM PRIVATE
  ${SEMLOC_ROSBAG_INCLUDE_DIR} ${SEMLOC_PLUGINLIB_INCLUDE_DIR} ${SEMLOC_CLASS_LOADER_INCLUDE_DIR}
  ${SEMLOC_RCPPUTILS_INCLUDE_DIR} ${SEMLOC_RCUTILS_INCLUDE_DIR} ${SEMLOC_AMENT_INDEX_INCLUDE_DIR}
  ${SEMLOC_ROS_MSGS_INCLUDE_DIR} ${SEMLOC_TF2_MSGS_INCLUDE_DIR})
target_link_libraries(semloc_rosbag PUBLIC semloc_core PRIVATE ${_semloc_ros_libraries})
# ROS 1's generated message headers use std::allocator<void>::rebind, which C++20
# removed: the one file that includes them (and no semloc header) is compiled as C++17
# (the flag comes after the target's -std=c++20).
set_source_files_properties(rosbag/ros1_bag.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
