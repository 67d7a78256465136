find_package(GTest REQUIRED)
include(GoogleTest)

add_executable(semloc_tests
  camera_model_test.cc
  dataset_test.cc
  equirect_test.cc
  imu_model_test.cc
  laser_model_test.cc
  scenario_test.cc
  trajectory_test.cc
)
target_link_libraries(semloc_tests PRIVATE semloc_harness semloc_sim semloc_localization semloc_warnings GTest::gtest_main)
target_compile_definitions(semloc_tests PRIVATE
  SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SEMLOC_BINARY="$<TARGET_FILE:semloc>")
add_dependencies(semloc_tests semloc)
gtest_discover_tests(semloc_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
