# libsemloc_core: the vocabulary every layer shares -- messages, angles and the
# equirectangular camera, geometry and the floor plan, occupancy grids and map_server
# I/O, datasets and log readers, RNG, CSV, stage timers, errors. Depends on nothing of ours.
add_library(semloc_core
  angles.cc
  carmen_log.cc
  csv.cc
  dataset.cc
  equirect.cc
  geometry2d.cc
  map_io.cc
  occupancy_grid.cc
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
  PRIVATE nlohmann_json::nlohmann_json yaml-cpp ZLIB::ZLIB opencv_imgproc opencv_imgcodecs)
target_include_directories(semloc_core PUBLIC $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>)
