# libsemloc_sim: the synthetic world, motion and sensors. Depends on
# localization/core messages only; the pipeline never links against it.
add_library(semloc_sim
  world/collision_world.cc
  world/scenario.cc
  world/yaml_section.cc
  motion/trajectory.cc
  sensors/camera_model.cc
  sensors/feature_model.cc
  sensors/imu_model.cc
  sensors/laser_model.cc
  sensors/odometry_model.cc
  sensors/renderer.cc
  simulator.cc
)
add_library(semloc::sim ALIAS semloc_sim)
target_include_directories(semloc_sim PUBLIC ${PROJECT_SOURCE_DIR} PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(semloc_sim
  PUBLIC semloc_localization yaml-cpp Eigen3::Eigen
  PRIVATE semloc_warnings ${BULLET_LIBRARIES})
