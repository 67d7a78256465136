# Sourced by scripts/fuzz.sh and scripts/sanitize.sh: configures one clang build with
# ASan + UBSan (every UBSan check fatal) and libFuzzer's coverage instrumentation, so
# that the fuzz targets and the sanitized unit tests share one build of the libraries.
#   sanitize_configure ROOT BUILD
sanitize_configure() {
  cmake -S "$1" -B "$2" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSEMLOC_FUZZ=ON \
    -DSEMLOC_BUILD_TESTS=ON -DSEMLOC_BUILD_BENCHMARKS=OFF \
    "-DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined" > /dev/null
}
