# Plugins that semloc must refuse with a clear error (the ctest package.consumer): one
# built for another plugin ABI, one whose types have other layouts.
cmake_minimum_required(VERSION 3.22)
project(semloc_bad_plugins LANGUAGES CXX)
find_package(semloc 0.1 REQUIRED)
foreach(kind abi layout)
  add_library(bad_${kind} MODULE bad_plugin.cc)
  target_compile_definitions(bad_${kind} PRIVATE BAD_$<UPPER_CASE:${kind}>)
  target_link_libraries(bad_${kind} PRIVATE semloc::plugin_api)
endforeach()
