// Placeholder replaced below.
#include <benchmark/benchmark.h>
