cmake_minimum_required(VERSION 3.22)
project(semloc VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

option(SEMLOC_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SEMLOC_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(SEMLOC_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs features2d videoio)
find_package(Bullet REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# Header-only: the harness's exact t and normal quantiles (bench/harness/statistics.h).
find_package(Boost 1.74 REQUIRED)

# The Python module (python/) is a shared object holding semloc's static libraries: their
# code is position-independent; -fno-semantic-interposition keeps GCC inlining and
# optimizing calls within a library as it does for the semloc program.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)
# Debian's Python 3, whose pybind11, numpy and pytest the module and its tests use, rather
# than one a version manager put first on PATH.
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python 3 interpreter")
endif()

# Per-library include roots and warning flags (not global ones): cmake/SemlocLibrary.cmake.
include(cmake/SemlocLibrary.cmake)

# The layers, bottom up: core -> sim, core -> localization (-> reloc) -> bench.
add_subdirectory(core)
add_subdirectory(localization)
add_subdirectory(sim)
add_subdirectory(bench)
add_subdirectory(python)

# cmake --install: the three libraries, their headers under include/semloc/, and the
# package that find_package(semloc) reads (semloc::core, semloc::sim, semloc::localization,
# and semloc::plugin_api, the headers a localization plugin builds against).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS semloc_core semloc_sim semloc_localization semloc_plugin_api EXPORT semlocTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY core/ DESTINATION include/semloc/core FILES_MATCHING PATTERN "*.h")
install(DIRECTORY sim/ DESTINATION include/semloc/sim FILES_MATCHING PATTERN "*.h")
install(DIRECTORY localization/ DESTINATION include/semloc/localization FILES_MATCHING PATTERN "*.h"
        PATTERN reloc EXCLUDE)
install(EXPORT semlocTargets NAMESPACE semloc:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semloc)
configure_package_config_file(cmake/semlocConfig.cmake.in ${PROJECT_BINARY_DIR}/semlocConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semloc)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/semlocConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/semlocConfig.cmake ${PROJECT_BINARY_DIR}/semlocConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/semloc)

# Each library's direct links, for scripts/check_layers.py --build (the layers table).
set(_links "")
foreach(t semloc_core semloc_rosbag semloc_sim semloc_localization semloc_reloc semloc_torch semloc_harness semloc semloc_micro_benchmarks semloc_python)
  if(TARGET ${t})
    string(APPEND _links "${t}: $<TARGET_PROPERTY:${t},LINK_LIBRARIES>\n")
  endif()
endforeach()
file(GENERATE OUTPUT ${PROJECT_BINARY_DIR}/semloc_links.txt CONTENT "${_links}")

if(SEMLOC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SEMLOC_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
