# The harness: the `semloc` command (runner, reports, plots) and micro-benchmarks.
add_library(semloc_harness
  harness/plot.cc
  harness/bench_plot.cc
  harness/commands.cc
  harness/evaluator.cc
  harness/maps.cc
  harness/options.cc
  harness/reloc.cc
  harness/sweep.cc
)
target_include_directories(semloc_harness PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(semloc_harness
  PUBLIC semloc_sim semloc_localization
  PRIVATE semloc_reloc semloc_warnings ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
target_include_directories(semloc_harness PRIVATE ${OpenCV_INCLUDE_DIRS})

add_executable(semloc semloc_main.cc)
target_link_libraries(semloc PRIVATE semloc_harness semloc_warnings CLI11::CLI11)

if(SEMLOC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(semloc_micro_benchmarks micro/sim_benchmark.cc micro/mcl_benchmark.cc micro/image_benchmark.cc micro/laser_benchmark.cc)
  target_link_libraries(semloc_micro_benchmarks PRIVATE semloc_sim semloc_localization semloc_reloc semloc_warnings opencv_features2d opencv_imgproc benchmark::benchmark_main)
  target_compile_definitions(semloc_micro_benchmarks PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
