# The harness: the `semloc` command (runner, reports, plots) and micro-benchmarks. The
# top layer: links sim, localization and reloc.
add_library(semloc_harness
  harness/plot.cc
  harness/bench_plot.cc
  harness/commands.cc
  harness/evaluator.cc
  harness/maps.cc
  harness/memory_estimate.cc
  harness/metrics.cc
  harness/options.cc
  harness/pcrlb.cc
  harness/progress.cc
  harness/provenance.cc
  harness/reloc_eval.cc
  harness/report.cc
  harness/reloc_replay.cc
  harness/reloc_scene.cc
  harness/reloc_table.cc
  harness/reloc_train.cc
  harness/reloc_trial.cc
  harness/statistics.cc
  harness/sweep.cc
  harness/video.cc
)
semloc_public_folder(semloc_harness bench)
semloc_warnings(semloc_harness)
target_link_libraries(semloc_harness
  PUBLIC semloc_sim semloc_localization
  PRIVATE semloc_reloc semloc_rosbag ${OpenCV_LIBS} nlohmann_json::nlohmann_json Boost::headers ZLIB::ZLIB)
target_compile_definitions(semloc_harness PRIVATE SEMLOC_VERSION="${PROJECT_VERSION}"
                           SEMLOC_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
# The commit every output records (bench/harness/provenance.h), taken again at each build.
set(_semloc_commit_cc ${PROJECT_BINARY_DIR}/generated/build_commit.cc)
execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUTPUT=${_semloc_commit_cc}
                -P ${PROJECT_SOURCE_DIR}/cmake/provenance.cmake)
add_custom_target(semloc_build_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR} -DOUTPUT=${_semloc_commit_cc}
          -P ${PROJECT_SOURCE_DIR}/cmake/provenance.cmake
  BYPRODUCTS ${_semloc_commit_cc} VERBATIM)
target_sources(semloc_harness PRIVATE ${_semloc_commit_cc})
add_dependencies(semloc_harness semloc_build_commit)

add_executable(semloc semloc_main.cc)
semloc_warnings(semloc)
target_link_libraries(semloc PRIVATE semloc_harness CLI11::CLI11)
target_compile_definitions(semloc PRIVATE SEMLOC_VERSION="${PROJECT_VERSION}")
# A localization plugin (localization/plugin.h) may call semloc's own functions (its
# filters, models, the registry of methods): the program exports its symbols to the
# libraries it loads, as an interpreter does to its extension modules.
set_target_properties(semloc PROPERTIES ENABLE_EXPORTS ON)

if(SEMLOC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(semloc_micro_benchmarks micro/sim_benchmark.cc micro/mcl_benchmark.cc micro/image_benchmark.cc micro/laser_benchmark.cc)
  semloc_warnings(semloc_micro_benchmarks)
  target_link_libraries(semloc_micro_benchmarks PRIVATE semloc_sim semloc_localization semloc_reloc opencv_features2d opencv_imgproc benchmark::benchmark_main)
  target_compile_definitions(semloc_micro_benchmarks PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
