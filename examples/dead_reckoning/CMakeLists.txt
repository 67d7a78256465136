# A localization method built outside semloc, against its installed package, as a plugin
# that `semloc run`, `sweep` and `ablate` load by path (docs/plugins.md):
#   cmake -S examples/dead_reckoning -B out/dr -DCMAKE_PREFIX_PATH=PREFIX && cmake --build out/dr
# gives out/dr/libsemloc_dead_reckoning.so.
cmake_minimum_required(VERSION 3.22)
project(semloc_dead_reckoning LANGUAGES CXX)
find_package(semloc 0.1 REQUIRED)
add_library(semloc_dead_reckoning MODULE dead_reckoning.cc)
# semloc's headers only: the semloc program that loads the plugin holds its libraries.
target_link_libraries(semloc_dead_reckoning PRIVATE semloc::plugin_api)
set_target_properties(semloc_dead_reckoning PROPERTIES PREFIX "lib" CXX_VISIBILITY_PRESET hidden)
