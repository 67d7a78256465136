// Integers read from JSON without undefined behaviour. nlohmann's get<int>() and its
// implicit conversions static_cast whatever number is there: 1e300 or -1.0 to an
// integer type is undefined behaviour (UBSan's float-cast-overflow; found by
// tests/fuzz/dataset), and 2^40 to int silently wraps. JsonInt takes only an integral
// JSON number that fits Int, else throws nlohmann's out_of_range (id 406; 403 when the
// key is missing, as at() does), which the readers already turn into their InputError
// with the file's name.
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <type_traits>
#include <utility>

namespace semloc {

// object[key] as an Int.
template <class Int>
Int JsonInt(const nlohmann::json& object, const std::string& key) {
  const nlohmann::json& v = object.at(key);
  static_assert(std::is_integral_v<Int> && !std::is_same_v<Int, bool>);
  bool fits = false;
  if (v.is_number_unsigned()) {
    fits = std::in_range<Int>(v.get<uint64_t>());
  } else if (v.is_number_integer()) {
    fits = std::in_range<Int>(v.get<int64_t>());
  }
  if (!fits) {
    throw nlohmann::json::out_of_range::create(
        406,
        "key '" + key + "': expected an integer from " + std::to_string(std::numeric_limits<Int>::min()) + " to " +
            std::to_string(std::numeric_limits<Int>::max()) + ", found " + v.dump(),
        &v);
  }
  return v.is_number_unsigned() ? static_cast<Int>(v.get<uint64_t>()) : static_cast<Int>(v.get<int64_t>());
}

}  // namespace semloc
