#pragma once

// Helpers shared by the recorder tests: scratch folders and self-checking payloads.

#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "scratch_dir.h"

namespace svr::bag::test {

/// A scratch folder for one test (tests/support/scratch_dir.h) named after this suite.
class ScratchDir : public svr::testing::ScratchDir {
 public:
  explicit ScratchDir(const std::string& tag) : svr::testing::ScratchDir("svr_bag_", tag) {}
};

inline std::uint32_t Fnv1a(const std::uint8_t* p, std::size_t n) {
  std::uint32_t h = 2166136261U;
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 16777619U;
  return h;
}

/// A CDR-like payload that proves its own integrity:
/// [00 01 00 00 encapsulation][u64 index][u32 size][filler...][u32 FNV-1a of all before].
inline std::vector<std::uint8_t> MakePayload(std::uint64_t index, std::size_t size) {
  const std::size_t header = 4 + 8 + 4;
  if (size < header + 4) size = header + 4;
  std::vector<std::uint8_t> v(size);
  v[0] = 0x00;
  v[1] = 0x01;  // CDR_LE
  std::memcpy(v.data() + 4, &index, 8);
  const auto n = static_cast<std::uint32_t>(size);
  std::memcpy(v.data() + 12, &n, 4);
  for (std::size_t i = header; i + 4 < size; ++i) v[i] = static_cast<std::uint8_t>((index * 131U + i * 7U) & 0xFFU);
  const std::uint32_t sum = Fnv1a(v.data(), size - 4);
  std::memcpy(v.data() + size - 4, &sum, 4);
  return v;
}

/// The index MakePayload() encoded, or nullopt if the payload is damaged.
inline std::optional<std::uint64_t> CheckPayload(const std::vector<std::uint8_t>& v) {
  if (v.size() < 20 || v[0] != 0x00 || v[1] != 0x01) return std::nullopt;
  std::uint32_t n = 0;
  std::memcpy(&n, v.data() + 12, 4);
  if (n != v.size()) return std::nullopt;
  std::uint32_t sum = 0;
  std::memcpy(&sum, v.data() + v.size() - 4, 4);
  if (sum != Fnv1a(v.data(), v.size() - 4)) return std::nullopt;
  std::uint64_t index = 0;
  std::memcpy(&index, v.data() + 4, 8);
  return index;
}

}  // namespace svr::bag::test
