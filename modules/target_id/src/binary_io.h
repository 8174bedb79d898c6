// Little helpers for the model file (model_file.cc): append plain values to a
// byte buffer, and read them back with bounds checks. Values are stored in
// the machine's byte order; the file's magic number catches a file from a
// machine of the other order (it would read as garbage and fail the magic).
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace pmf::target_id {

class ByteWriter {
 public:
  template <typename T>
  void Put(T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* bytes = reinterpret_cast<const char*>(&value);
    buffer_.append(bytes, sizeof(T));
  }
  void PutBytes(const void* data, std::size_t size) {
    buffer_.append(static_cast<const char*>(data), size);
  }
  void PutString(std::string_view text) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(text.size()));
    PutBytes(text.data(), text.size());
  }
  template <typename T>
  void PutVector(const std::vector<T>& values) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(values.size()));
    for (const T& v : values) Put<T>(v);
  }
  const std::string& bytes() const { return buffer_; }

 private:
  std::string buffer_;
};

// Every Get returns false (and leaves the reader failed) past the end.
class ByteReader {
 public:
  explicit ByteReader(std::string_view bytes) : bytes_(bytes) {}

  template <typename T>
  bool Get(T* value) {
    static_assert(std::is_trivially_copyable_v<T>);
    return GetBytes(value, sizeof(T));
  }
  bool GetBytes(void* out, std::size_t size) {
    if (failed_ || size > bytes_.size() - offset_) {
      failed_ = true;
      return false;
    }
    std::memcpy(out, bytes_.data() + offset_, size);
    offset_ += size;
    return true;
  }
  bool GetString(std::string* text, std::uint32_t max_size) {
    std::uint32_t size = 0;
    if (!Get(&size) || size > max_size || size > bytes_.size() - offset_) return Fail();
    text->assign(bytes_.data() + offset_, size);
    offset_ += size;
    return true;
  }
  template <typename T>
  bool GetVector(std::vector<T>* values, std::uint32_t max_size) {
    std::uint32_t size = 0;
    if (!Get(&size) || size > max_size || size * sizeof(T) > bytes_.size() - offset_) {
      return Fail();
    }
    values->resize(size);
    for (T& v : *values) Get(&v);
    return !failed_;
  }
  bool at_end() const { return offset_ == bytes_.size(); }
  bool failed() const { return failed_; }

 private:
  bool Fail() {
    failed_ = true;
    return false;
  }
  std::string_view bytes_;
  std::size_t offset_ = 0;
  bool failed_ = false;
};

// FNV-1a, 64 bit: detects damaged bytes (not an attacker).
inline std::uint64_t Fnv1a64(std::string_view bytes) {
  std::uint64_t hash = 0xcbf29ce484222325ull;
  for (unsigned char c : bytes) {
    hash ^= c;
    hash *= 0x100000001b3ull;
  }
  return hash;
}

}  // namespace pmf::target_id
