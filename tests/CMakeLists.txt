find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(semloc_tests
  camera_model_test.cc
  carmen_test.cc
  dataset_test.cc
  equirect_test.cc
  imu_model_test.cc
  laser_mcl_test.cc
  mode_verifier_test.cc
  laser_model_test.cc
  map_io_test.cc
  mcl_index_test.cc
  pipeline_test.cc
  reloc_test.cc
  renderer_test.cc
  image_features_test.cc
  scenario_test.cc
  sweep_test.cc
  trajectory_test.cc
)
semloc_warnings(semloc_tests)
target_include_directories(semloc_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(semloc_tests PRIVATE semloc_harness semloc_reloc semloc_sim semloc_localization ZLIB::ZLIB GTest::gtest_main)
target_compile_definitions(semloc_tests PRIVATE
  SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMLOC_BINARY="$<TARGET_FILE:semloc>")
add_dependencies(semloc_tests semloc)
gtest_discover_tests(semloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)

# Scenario regression: every scenario in scenarios/ is a test of its own expect: bounds.
file(GLOB SEMLOC_SCENARIOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
foreach(scenario ${SEMLOC_SCENARIOS})
  get_filename_component(name ${scenario} NAME_WE)
  add_test(NAME scenario.${name}
           COMMAND semloc run ${scenario} -o ${CMAKE_BINARY_DIR}/scenario_runs/${name} --check)
  set_tests_properties(scenario.${name} PROPERTIES LABELS scenario TIMEOUT 600)
endforeach()
