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
  laser_localizer.cc
  localizer.cc
  plugin.cc
  pipeline.cc
  semantic_localizer.cc
)
add_library(semloc::localization ALIAS semloc_localization)
set_target_properties(semloc_localization PROPERTIES EXPORT_NAME localization)
semloc_public_folder(semloc_localization localization)
semloc_warnings(semloc_localization)
target_link_libraries(semloc_localization
  PUBLIC semloc_core
  PRIVATE opencv_imgproc opencv_features2d ${CMAKE_DL_LIBS})
# semloc::plugin_api: what a localization plugin (localization/plugin.h) compiles against:
# semloc's core and localization headers and their header-only dependencies, and no
# library of semloc's -- the semloc program that loads the plugin holds those, and
# exports their symbols to it (bench/CMakeLists.txt: ENABLE_EXPORTS).
add_library(semloc_plugin_api INTERFACE)
add_library(semloc::plugin_api ALIAS semloc_plugin_api)
set_target_properties(semloc_plugin_api PROPERTIES EXPORT_NAME plugin_api)
target_compile_features(semloc_plugin_api INTERFACE cxx_std_20)
target_include_directories(semloc_plugin_api INTERFACE
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include/semloc_core>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include/semloc_localization>
  $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>
  $<INSTALL_INTERFACE:include/semloc>)
target_link_libraries(semloc_plugin_api INTERFACE Eigen3::Eigen opencv_core nlohmann_json::nlohmann_json)

# Nothing reads errno or enables floating-point traps: without them sqrt/exp need no
# error branch and masked loops (the semantic MCL's directions) can vectorise. Values are
# unchanged (no -ffast-math: IEEE results, same bytes).
target_compile_options(semloc_localization PRIVATE -fno-math-errno -fno-trapping-math)

# libsemloc_reloc: Relocation-Net. Its checks, the model file's archive check and the
# laser images are in this library; the network (libtorch) in the module
# libsemloc_torch.so, which it loads with dlopen the first time a network is made or read
# (reloc/torch_module.h): libtorch's operator registration costs every program that links
# it 0.45 s of start-up, and most commands never use it.
# minizip (Debian's libminizip-dev): a model file's zip entries are read through and their
# CRC-32s checked before libtorch parses any of them (RelocationNet::Load).
find_path(MINIZIP_INCLUDE_DIR minizip/unzip.h REQUIRED)
find_library(MINIZIP_LIBRARY minizip REQUIRED)
add_library(semloc_reloc reloc/laser_image.cc reloc/relocation_net.cc)
semloc_warnings(semloc_reloc)
target_include_directories(semloc_reloc SYSTEM PRIVATE ${MINIZIP_INCLUDE_DIR})
target_link_libraries(semloc_reloc PUBLIC semloc_localization PRIVATE opencv_imgproc ${MINIZIP_LIBRARY} ${CMAKE_DL_LIBS})
# Every program that can make a network gets the module built beside it (build/lib/).
add_dependencies(semloc_reloc semloc_torch)

find_package(Torch REQUIRED)
add_library(semloc_torch MODULE reloc/torch_module.cc)
semloc_warnings(semloc_torch)
set_target_properties(semloc_torch PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib
                      CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
# Our headers only, not our libraries: the module uses header-only parts of ours, and
# --no-undefined makes any other use a link error rather than a failure at dlopen (not in
# the sanitizer build, whose runtime is the program's).
target_include_directories(semloc_torch PRIVATE $<TARGET_PROPERTY:semloc_core,INTERFACE_INCLUDE_DIRECTORIES>
                           $<TARGET_PROPERTY:semloc_localization,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(semloc_torch PRIVATE Eigen3::Eigen opencv_core ${TORCH_LIBRARIES} ZLIB::ZLIB)
target_link_options(semloc_torch PRIVATE -Wl,--as-needed)
if(NOT CMAKE_CXX_FLAGS MATCHES "sanitize")
  target_link_options(semloc_torch PRIVATE -Wl,--no-undefined)
endif()
# clang 14 with libstdc++ 12 rejects libtorch 1.13's headers in C++20 (std::vector of the
# incomplete c10::IValue in a constexpr context); they compile as C++17, which the module
# is. Only the sanitizer/fuzz build (scripts/lib/clang-sanitize.sh) uses clang.
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # A source file's options come after the target's -std=c++20, and the last -std wins.
  set_source_files_properties(reloc/torch_module.cc PROPERTIES COMPILE_OPTIONS -std=c++17)
endif()
