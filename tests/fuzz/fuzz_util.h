// Shared by the libFuzzer targets (scripts/fuzz.sh): a scratch directory of the process
// and the rule every target checks -- an input may be rejected only with an InputError
// (`error: file:line: …`, exit 2); any other exception, a crash, a hang or a huge
// allocation is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace semloc::fuzz {

inline const std::filesystem::path& ScratchDir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("semloc_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline void WriteFile(const std::filesystem::path& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// The input cut at NUL bytes into `parts` pieces (the last takes the rest; missing ones
// are empty).
inline std::vector<std::string_view> Split(const uint8_t* data, size_t size, size_t parts) {
  std::string_view all(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> out;
  for (size_t k = 0; k + 1 < parts; ++k) {
    const size_t nul = all.find('\0');
    out.push_back(all.substr(0, nul));
    all = nul == std::string_view::npos ? std::string_view() : all.substr(nul + 1);
  }
  out.push_back(all);
  return out;
}

}  // namespace semloc::fuzz
