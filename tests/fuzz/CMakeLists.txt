# libFuzzer targets (configure with clang and -DSEMLOC_FUZZ=ON; scripts/fuzz.sh does it):
# the scenario loader, the dataset reader, the CARMEN reader and map_server maps.
foreach(target scenario dataset carmen map)
  add_executable(semloc_fuzz_${target} ${target}_fuzz.cc)
  target_link_libraries(semloc_fuzz_${target} PRIVATE semloc_sim)
  target_compile_options(semloc_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  target_link_options(semloc_fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
