#pragma once
// The two-call idiom of every xrEnumerate* and string query: capacity 0 asks the count, a
// smaller capacity than needed is XR_ERROR_SIZE_INSUFFICIENT (count still written).
#include <openxr/openxr.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>

namespace mhg::xr {

template <class T, class Fill>
XrResult twoCall(uint32_t capacity, uint32_t* count, T* out, uint32_t n, Fill fill) {
  if (!count) return XR_ERROR_VALIDATION_FAILURE;
  *count = n;
  if (capacity == 0) return XR_SUCCESS;
  if (capacity < n) return XR_ERROR_SIZE_INSUFFICIENT;
  if (!out) return XR_ERROR_VALIDATION_FAILURE;
  for (uint32_t i = 0; i < n; ++i) fill(out[i], i);
  return XR_SUCCESS;
}

// A string, its terminating zero counted.
inline XrResult twoCallString(uint32_t capacity, uint32_t* count, char* out, const std::string& s) {
  return twoCall(capacity, count, out, static_cast<uint32_t>(s.size() + 1),
                 [&](char& c, uint32_t i) { c = i < s.size() ? s[i] : '\0'; });
}

// Copies into a fixed char array of an XR struct, truncated and terminated.
template <size_t N>
void copyName(char (&dst)[N], const std::string& src) {
  const size_t n = std::min(N - 1, src.size());
  std::memcpy(dst, src.data(), n);
  dst[n] = '\0';
}

}  // namespace mhg::xr
