// FNV-1a, 64 bit: the hash of scenes (canonical JSON text) and of states (raw bytes).
// Chosen because it is fixed, documented and three lines long in any language, so the
// pipeline and the tests can recompute it; it is a content key, not a cryptographic hash.
#pragma once
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

namespace vdwgran {

class Fnv1a {
 public:
  void add_bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) {
      h_ ^= p[k];
      h_ *= 0x100000001b3ULL;
    }
  }
  void add(std::string_view s) { add_bytes(s.data(), s.size()); }
  void add(const std::vector<double>& v) { add_bytes(v.data(), v.size() * sizeof(double)); }
  template <class T>
  void add_value(T v) {
    add_bytes(&v, sizeof(T));
  }
  std::uint64_t value() const { return h_; }
  std::string hex() const {
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h_));
    return buf;
  }

 private:
  std::uint64_t h_ = 0xcbf29ce484222325ULL;
};

inline std::string fnv1a_hex(std::string_view s) {
  Fnv1a h;
  h.add(s);
  return h.hex();
}

}  // namespace vdwgran
