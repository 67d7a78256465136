# A project outside semloc that uses its installed package (the ctest package.consumer).
cmake_minimum_required(VERSION 3.22)
project(semloc_consumer LANGUAGES CXX)
find_package(semloc 0.1 REQUIRED)
add_executable(consumer consumer.cc)
target_link_libraries(consumer PRIVATE semloc::localization semloc::sim)
