# Plugins for the ctest package.consumer: two that semloc must refuse with a clear error
# (one built for another plugin ABI, one whose types have other layouts), and semloc's
# own semantic method made through the plugin path.
cmake_minimum_required(VERSION 3.22)
project(semloc_bad_plugins LANGUAGES CXX)
find_package(semloc 0.1 REQUIRED)
foreach(kind abi layout)
  add_library(bad_${kind} MODULE bad_plugin.cc)
  target_compile_definitions(bad_${kind} PRIVATE BAD_$<UPPER_CASE:${kind}>)
  target_link_libraries(bad_${kind} PRIVATE semloc::plugin_api)
endforeach()
add_library(builtin_semantic MODULE builtin_semantic.cc)
target_link_libraries(builtin_semantic PRIVATE semloc::plugin_api)
