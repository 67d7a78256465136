# libsemloc_localization: the real pipeline. Knows nothing of sim/.
add_library(semloc_localization
  core/angles.cc
  core/carmen_log.cc
  core/csv.cc
  core/dataset.cc
  core/equirect.cc
  core/geometry2d.cc
  core/rng.cc
  core/stage_timer.cc
  frontend/box_tracker.cc
  frontend/image_features.cc
  frontend/spherical_ransac.cc
  laser/laser_mcl.cc
  laser/mode_verifier.cc
  laser/grid_mapping.cc
  laser/map_io.cc
  laser/occupancy_grid.cc
  mcl/particles.cc
  mcl/semantic_mcl.cc
  pipeline.cc
)
add_library(semloc::localization ALIAS semloc_localization)
target_include_directories(semloc_localization PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semloc_localization
  PUBLIC Eigen3::Eigen opencv_core
  PRIVATE semloc_warnings nlohmann_json::nlohmann_json yaml-cpp ZLIB::ZLIB opencv_imgproc opencv_imgcodecs opencv_features2d)
target_include_directories(semloc_localization PUBLIC ${OpenCV_INCLUDE_DIRS})
# Nothing reads errno or enables floating-point traps: without them sqrt/exp need no
# error branch and masked loops (the semantic MCL's directions) can vectorise. Values are
# unchanged (no -ffast-math: IEEE results, same bytes).
target_compile_options(semloc_localization PRIVATE -fno-math-errno -fno-trapping-math)

# libsemloc_reloc: Relocation-Net (libtorch). Torch headers stay in this folder's .cc files.
find_package(Torch REQUIRED)
add_library(semloc_reloc reloc/laser_image.cc reloc/relocation_net.cc)
target_include_directories(semloc_reloc PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semloc_reloc PUBLIC semloc_localization PRIVATE semloc_warnings ${TORCH_LIBRARIES} opencv_imgproc)
