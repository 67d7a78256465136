# libFuzzer targets (configure with clang and -DSEMLOC_FUZZ=ON; scripts/fuzz.sh does it):
# the scenario loader, the dataset reader, the CARMEN reader, map_server maps, the sweep
# file, Google Benchmark JSON and the relocation model loader.
function(semloc_fuzz_target name)
  add_executable(semloc_fuzz_${name} ${name}_fuzz.cc)
  target_link_libraries(semloc_fuzz_${name} PRIVATE ${ARGN})
  target_compile_options(semloc_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(semloc_fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(semloc_fuzz_${name} PRIVATE SEMLOC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endfunction()
foreach(target scenario dataset carmen map)
  semloc_fuzz_target(${target} semloc_sim)
endforeach()
semloc_fuzz_target(sweep semloc_harness)
semloc_fuzz_target(bench_json semloc_harness)
semloc_fuzz_target(model semloc_reloc)
