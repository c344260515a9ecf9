// A small checksummed binary container for what the daemon keeps on disk (frames,
// checkpoints): an 8-byte magic, a uint32 version, then fields appended in order (scalars,
// and arrays as a uint64 element count + raw little-endian elements), then the CRC-32 of all
// bytes before it. Reading checks magic, version, bounds and the CRC before anything is used.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "base/status.h"

namespace mpm {

class BlobWriter {
 public:
  BlobWriter(std::string_view magic, std::uint32_t version);
  template <typename T>
  void Put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
  }
  template <typename T>
  void PutArray(const std::vector<T>& values) {  // T: plain data (Eigen fixed-size is fine)
    static_assert(std::is_standard_layout_v<T>);
    Put<std::uint64_t>(values.size());
    bytes_.append(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
  }
  void PutString(std::string_view s) {
    Put<std::uint64_t>(s.size());
    bytes_.append(s);
  }
  // Appends the CRC-32 and returns the finished bytes.
  std::string Finish();

 private:
  std::string bytes_;
};

class BlobReader {
 public:
  // DATA_LOSS naming `name` when the magic, version or CRC-32 is wrong or the data is short.
  Status Open(std::string bytes, std::string_view magic, std::uint32_t version, std::string name);
  template <typename T>
  bool Get(T* value) {
    if (pos_ + sizeof(T) > end_) return false;
    std::memcpy(value, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return true;
  }
  template <typename T>
  bool GetArray(std::vector<T>* values) {
    std::uint64_t n = 0;
    if (!Get(&n) || n > (end_ - pos_) / sizeof(T)) return false;
    values->resize(n);
    // An empty vector's data() may be null, and memcpy from or to null is undefined even for
    // 0 bytes (UBSan found it: a frame file's empty collider normals).
    if (n > 0) std::memcpy(static_cast<void*>(values->data()), bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return true;
  }
  bool GetString(std::string* s);
  // Whether every byte has been read (for fields a newer writer appends).
  bool AtEnd() const { return pos_ == end_; }
  // OK if every byte was consumed; DATA_LOSS otherwise (or after a failed Get).
  Status Done(bool ok) const;

 private:
  std::string bytes_;
  std::string name_;
  std::size_t pos_ = 0, end_ = 0;
};

}  // namespace mpm
