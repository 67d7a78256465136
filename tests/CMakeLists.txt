# One GoogleTest executable per library, in folders that mirror the source tree, so
# that a change in core/ or sim/ relinks neither torch nor the harness.
find_package(GTest REQUIRED)
include(GoogleTest)

# semloc_test(NAME LIBRARIES... SOURCES...): tests/<NAME>/*_test.cc linked with the
# libraries they exercise; each TEST is a ctest of label `unit`.
function(semloc_test name)
  cmake_parse_arguments(ARG "" "" "LIBRARIES;SOURCES" ${ARGN})
  add_executable(semloc_${name}_tests ${ARG_SOURCES})
  semloc_warnings(semloc_${name}_tests)
  target_include_directories(semloc_${name}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # test_util.h
  target_link_libraries(semloc_${name}_tests PRIVATE ${ARG_LIBRARIES} GTest::gtest_main)
  target_compile_definitions(semloc_${name}_tests PRIVATE
    SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SEMLOC_VERSION="${PROJECT_VERSION}"
    SEMLOC_BINARY="$<TARGET_FILE:semloc>")
  gtest_discover_tests(semloc_${name}_tests DISCOVERY_TIMEOUT 60 PROPERTIES LABELS unit)
endfunction()

semloc_test(core LIBRARIES semloc_core SOURCES
  core/columnar_test.cc
  core/equirect_test.cc
  core/geometry2d_test.cc
  core/output_files_test.cc
  core/read_ahead_test.cc
  core/rng_test.cc)
semloc_test(sim LIBRARIES semloc_sim SOURCES
  sim/camera_model_test.cc
  sim/faults_test.cc
  sim/imu_model_test.cc
  sim/laser_model_test.cc
  sim/renderer_test.cc
  sim/scenario_test.cc
  sim/segment_grid_test.cc
  sim/simulator_test.cc
  sim/trajectory_test.cc
  sim/yaml_section_test.cc)
# The filters are exercised on the simulator's sensors: sim stands in for a recording.
semloc_test(localization LIBRARIES semloc_localization semloc_sim SOURCES
  localization/bearing_resection_test.cc
  localization/box_tracker_test.cc
  localization/fused_test.cc
  localization/laser_mcl_test.cc
  localization/localizer_test.cc
  localization/mcl_index_test.cc
  localization/mode_verifier_test.cc
  localization/options_test.cc
  localization/particle_cloud_test.cc
  localization/relocalizer_test.cc
  localization/semantic_mcl_test.cc
  localization/spherical_ransac_test.cc)
semloc_test(reloc LIBRARIES semloc_harness semloc_reloc nlohmann_json::nlohmann_json SOURCES
  reloc/reloc_test.cc
  reloc/trial_test.cc)
# The harness's commands run the semloc binary itself.
semloc_test(bench LIBRARIES semloc_harness semloc_rosbag ZLIB::ZLIB nlohmann_json::nlohmann_json ${OpenCV_LIBS} SOURCES
  bench/carmen_test.cc
  bench/dataset_test.cc
  bench/image_features_test.cc
  bench/map_io_test.cc
  bench/evaluator_test.cc
  bench/memory_estimate_test.cc
  bench/metrics_test.cc
  bench/pcrlb_test.cc
  bench/plot_test.cc
  bench/progress_test.cc
  bench/report_test.cc
  bench/rosbag_test.cc
  bench/cli_test.cc
  bench/statistics_test.cc
  bench/sweep_test.cc
  bench/video_test.cc)
add_dependencies(semloc_bench_tests semloc)
add_dependencies(semloc_reloc_tests semloc)

# The layers of docs/architecture.md, on the sources and the build's links; and the
# checker itself reporting a planted upward include.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layers.check COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py
         --root ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
add_test(NAME layers.self_test COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --self-test)
# An outside project built against the installed package.
add_test(NAME package.consumer COMMAND ${CMAKE_COMMAND} -DBUILD=${PROJECT_BINARY_DIR}
         -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/package -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/dead_reckoning
         -DSEMLOC=$<TARGET_FILE:semloc> -DSCENARIO=${PROJECT_SOURCE_DIR}/scenarios/classroom.yaml
         -DWORK=${PROJECT_BINARY_DIR}/package_consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run.cmake)
# The Python module (docs/python.md), with Debian's pytest and numpy.
if(SEMLOC_PYTHON_MODULE)
  add_test(NAME python.pytest COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider
           ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.pytest PROPERTIES LABELS unit ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SEMLOC_SOURCE_DIR=${PROJECT_SOURCE_DIR};SEMLOC_BINARY=$<TARGET_FILE:semloc>;MPLBACKEND=Agg")
endif()
# docs/scale-out.md's GNU parallel recipe, run as written: shards merged equal one sweep.
add_test(NAME scaleout.gnu_parallel COMMAND ${PROJECT_SOURCE_DIR}/tests/scaleout/gnu_parallel.sh $<TARGET_FILE:semloc>
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/scaleout_gnu_parallel)
set_tests_properties(layers.check layers.self_test package.consumer scaleout.gnu_parallel PROPERTIES LABELS unit)

# Scenario regression: every scenario in scenarios/ is a test of its own expect: bounds.
file(GLOB SEMLOC_SCENARIOS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenarios/*.yaml)
foreach(scenario ${SEMLOC_SCENARIOS})
  get_filename_component(name ${scenario} NAME_WE)
  add_test(NAME scenario.${name}
           COMMAND semloc run ${scenario} -o ${CMAKE_BINARY_DIR}/scenario_runs/${name} --check)
  set_tests_properties(scenario.${name} PROPERTIES LABELS scenario TIMEOUT 600)
endforeach()

# The libFuzzer targets of tests/fuzz under ASan + UBSan (scripts/fuzz.sh builds them with
# clang in build/fuzz/ first, hence one at a time): each replays its saved regression
# inputs, then runs a fixed number of executions (about 20 s each here) from the shipped
# seeds only, with libFuzzer's seed 1: CI explores about the same inputs on every run
# instead of new random ones each time. Not bit for bit: coverage differs by ~1% between
# two runs (cov 659-667 of map's), as the libraries' own threads and allocations vary.
# Longer, unseeded runs: scripts/fuzz.sh TARGET SECONDS [RUNS] (docs/architecture.md).
set(SEMLOC_FUZZ_RUNS scenario=40000 dataset=20000 carmen=60000 map=40000 sweep=25000 bench_json=20000 model=600)
foreach(entry ${SEMLOC_FUZZ_RUNS})
  string(REPLACE "=" ";" entry ${entry})
  list(GET entry 0 target)
  list(GET entry 1 runs)
  add_test(NAME fuzz.${target} COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz.sh ${target} 300 ${runs} 1)
  set_tests_properties(fuzz.${target} PROPERTIES LABELS fuzz RESOURCE_LOCK fuzz_build TIMEOUT 900
                       ENVIRONMENT SEMLOC_FUZZ_BUILD=${PROJECT_BINARY_DIR}/fuzz)
endforeach()

# The unit tests of core, sim and localization built with clang under ASan + UBSan + LSan
# in the fuzz targets' build (scripts/sanitize.sh; label `sanitize`). Any report fails.
add_test(NAME sanitize.unit COMMAND ${PROJECT_SOURCE_DIR}/scripts/sanitize.sh core sim localization)
set_tests_properties(sanitize.unit PROPERTIES LABELS sanitize RESOURCE_LOCK fuzz_build TIMEOUT 1800
                     ENVIRONMENT SEMLOC_FUZZ_BUILD=${PROJECT_BINARY_DIR}/fuzz)

# Faults (docs/scenario-format.md, "Faults"): a shipped scenario with one fault and the
# bound the filter must keep through it, over 3 seeds (label `scenario`).
# Further arguments: more --set overrides.
function(semloc_fault_test name scenario fault expect)
  set(more)
  foreach(o ${ARGN})
    list(APPEND more --set ${o})
  endforeach()
  add_test(NAME scenario.fault.${name}
           COMMAND semloc run ${PROJECT_SOURCE_DIR}/scenarios/${scenario}.yaml -o ${CMAKE_BINARY_DIR}/scenario_runs/fault_${name}
                   -q --check --set "faults=[${fault}]" --set "expect={${expect}}" ${more})
  set_tests_properties(scenario.fault.${name} PROPERTIES LABELS scenario TIMEOUT 600)
endfunction()
# Back under 0.5 m within 2 s of a 15 s camera blackout's end.
semloc_fault_test(classroom_camera_blackout classroom "{type: camera_blackout, t: 60, duration: 15}" "fault_recovery_s: 2.0, seeds: 3")
# A 0.05 rad/s gyro bias from 30 s on: the mean error while it lasts stays under 0.3 m.
semloc_fault_test(classroom_gyro_bias classroom "{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.05}" "fault_position_error_mean_m: 0.3, seeds: 3")
# A 0.2 rad/s gyro bias (11 deg/s, an uncalibrated part's) from 30 s on, with the bias as
# each particle's state (filter.semantic.imu.gyro_bias_sigma): the mean error while it
# lasts stays under 0.2 m (measured 0.145; 0.57 without the state: docs/results.md).
semloc_fault_test(classroom_gyro_bias_state classroom "{type: imu_bias_step, t: 30, axis: gyro_z, size: 0.2}"
                  "fault_position_error_mean_m: 0.2, seeds: 3"
                  localization.filter.semantic.imu.gyro_bias_sigma=0.02 localization.filter.semantic.imu.gyro_bias_walk=0.01)
# Five false detections per frame for 10 s: no worse than the classroom's own bound.
semloc_fault_test(classroom_false_positives classroom "{type: false_positives, t: 40, duration: 10, rate: 5}" "fault_position_error_mean_m: 0.25, seeds: 3")
# 30 % of the beams hit passers-by for 40 s: with the beam model, whose z_short term is
# for exactly these (the likelihood field misses 0.1 m: docs/results.md), the mean error
# stays under 0.1 m. 50 s of the walk, 2 seeds: the beam model is 35-70x slower.
semloc_fault_test(building31_laser_occlusion mit_building31 "{type: laser_occlusion, t: 10, duration: 40, fraction: 0.3}"
                  "fault_position_error_mean_m: 0.1, seeds: 2" duration=50 localization.filter.laser.model=beam)
# The wheels report half the motion for 3 s: back under 0.5 m within 2 s.
semloc_fault_test(building31_odometry_slip mit_building31 "{type: odometry_slip, t: 30, duration: 3, scale: 0.5}" "fault_recovery_s: 2.0, seeds: 3")
# Two tables and a chair moved after the map was made: the error after convergence stays
# within the classroom's own bound.
semloc_fault_test(classroom_map_change classroom
                  "{type: map_change, t: 0, object: 7, to: [2.5, 3.4, 0.0]}, {type: map_change, t: 0, object: 9, to: [7.0, 2.7, 0.3]}, {type: map_change, t: 0, object: 13, to: [1.8, 2.0, 0.5]}"
                  "position_error_mean_m: 0.25, seeds: 3")

# filter.semantic.box_centre (docs/results.md, "How far from optimal"): the classroom with
# each bearing predicted to the centre of its object's box stays below what the seed's
# model reaches on the same 3 seeds (position error 0.157 m, efficiency 4.8).
add_test(NAME scenario.classroom_box_centre
         COMMAND semloc run ${PROJECT_SOURCE_DIR}/scenarios/classroom.yaml -o ${CMAKE_BINARY_DIR}/scenario_runs/classroom_box_centre
                 -q --check --set localization.filter.semantic.box_centre=true
                 --set "expect={position_error_mean_m: 0.12, efficiency_position: 3.5, seeds: 3}")
set_tests_properties(scenario.classroom_box_centre PROPERTIES LABELS scenario TIMEOUT 600)
