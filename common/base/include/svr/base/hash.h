#pragma once

// FNV-1a 64: the content identity of datasets (a dataset's hash in its manifest, the hash a
// trained model records of the data it saw). Fast and dependency-free; it identifies content,
// it does not protect it (not a cryptographic hash).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace svr {

inline constexpr std::uint64_t kFnv1a64Offset = 14695981039346656037ULL;

/// FNV-1a 64 of @p size bytes at @p data, continuing from @p hash (the offset basis to start).
inline std::uint64_t Fnv1a64(const void* data, std::size_t size, std::uint64_t hash = kFnv1a64Offset) {
  const auto* bytes = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < size; ++i) hash = (hash ^ bytes[i]) * 1099511628211ULL;
  return hash;
}

/// @p hash as 16 lower-case hex digits.
inline std::string HashHex(std::uint64_t hash) {
  char text[17];
  std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace svr
