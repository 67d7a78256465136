# libsemloc_localization: the real pipeline (front ends, filters, sensor models).
# Links semloc_core only; never sim/, never torch.
add_library(semloc_localization
  frontend/box_tracker.cc
  frontend/image_features.cc
  frontend/spherical_ransac.cc
  laser/laser_mcl.cc
  laser/mode_verifier.cc
  laser/grid_mapping.cc
  laser/relocalizer.cc
  mcl/particle_cloud.cc
  mcl/particles.cc
  mcl/bearing_resection.cc
  mcl/semantic_mcl.cc
  pipeline.cc
)
add_library(semloc::localization ALIAS semloc_localization)
set_target_properties(semloc_localization PROPERTIES EXPORT_NAME localization)
semloc_public_folder(semloc_localization localization)
semloc_warnings(semloc_localization)
target_link_libraries(semloc_localization
  PUBLIC semloc_core
  PRIVATE opencv_imgproc opencv_features2d)
# Nothing reads errno or enables floating-point traps: without them sqrt/exp need no
# error branch and masked loops (the semantic MCL's directions) can vectorise. Values are
# unchanged (no -ffast-math: IEEE results, same bytes).
target_compile_options(semloc_localization PRIVATE -fno-math-errno -fno-trapping-math)

# libsemloc_reloc: Relocation-Net (libtorch). Torch headers stay in this folder's .cc
# files; its headers come with the localization folder, its symbols only with this library.
find_package(Torch REQUIRED)
add_library(semloc_reloc reloc/laser_image.cc reloc/relocation_net.cc)
semloc_warnings(semloc_reloc)
# minizip (Debian's libminizip-dev): a model file's zip entries are read through and their
# CRC-32s checked before libtorch parses any of them (RelocationNet::Load).
find_path(MINIZIP_INCLUDE_DIR minizip/unzip.h REQUIRED)
find_library(MINIZIP_LIBRARY minizip REQUIRED)
target_include_directories(semloc_reloc SYSTEM PRIVATE ${MINIZIP_INCLUDE_DIR})
target_link_libraries(semloc_reloc PUBLIC semloc_localization PRIVATE ${TORCH_LIBRARIES} opencv_imgproc ZLIB::ZLIB
                      ${MINIZIP_LIBRARY})
# clang 14 with libstdc++ 12 rejects libtorch 1.13's headers in C++20 (std::vector of the
# incomplete c10::IValue in a constexpr context); they compile as C++17, which this
# folder's two files are. Only the sanitizer/fuzz build (scripts/lib/clang-sanitize.sh)
# uses clang.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # A source file's options come after the target's -std=c++20, and the last -std wins.
  set_source_files_properties(reloc/laser_image.cc reloc/relocation_net.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
endif()
