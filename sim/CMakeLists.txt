# libsemloc_sim: the synthetic world, motion and sensors. Links semloc_core only: the
# pipeline never links against it, and it never sees the pipeline.
add_library(semloc_sim
  world/collision_world.cc
  world/scenario.cc
  world/segment_grid.cc
  world/yaml_section.cc
  motion/trajectory.cc
  sensors/camera_model.cc
  sensors/feature_model.cc
  sensors/imu_model.cc
  sensors/laser_model.cc
  sensors/odometry_model.cc
  sensors/renderer.cc
  relocation_data.cc
  simulator.cc
)
add_library(semloc::sim ALIAS semloc_sim)
set_target_properties(semloc_sim PROPERTIES EXPORT_NAME sim)
semloc_public_folder(semloc_sim sim)
semloc_warnings(semloc_sim)
target_include_directories(semloc_sim PRIVATE ${BULLET_INCLUDE_DIRS})
target_link_libraries(semloc_sim
  PUBLIC semloc_core yaml-cpp
  PRIVATE ${BULLET_LIBRARIES})
