// Reading and writing the ROS 1 wire format (little-endian scalars, time as
// uint32 sec + uint32 nsec, length-prefixed strings and arrays), shared by
// the event message codecs.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace e2vins {
namespace wire {

class Writer {
 public:
  explicit Writer(std::vector<uint8_t>* out) : out_(out) {}
  template <typename T>
  void put(T value) {
    const size_t at = out_->size();
    out_->resize(at + sizeof(T));
    std::memcpy(out_->data() + at, &value, sizeof(T));  // ROS 1 wire format is little-endian
  }
  void putTime(double t) {
    // ROS time is unsigned 32-bit seconds: clamp, since casting anything
    // outside that range (or NaN) is undefined behaviour.
    if (!(t >= 0.0)) t = 0.0;
    if (t > 4294967295.0) t = 4294967295.0;
    const double sec = std::floor(t);
    uint32_t nsec = static_cast<uint32_t>(std::llround((t - sec) * 1e9));
    uint32_t whole = static_cast<uint32_t>(sec);
    if (nsec >= 1000000000u) {
      nsec -= 1000000000u;
      ++whole;
    }
    put<uint32_t>(whole);
    put<uint32_t>(nsec);
  }
  // uint32 length, then the bytes (string, uint8[]).
  void putBytes(const void* data, size_t n) {
    put<uint32_t>(static_cast<uint32_t>(n));
    const auto* p = static_cast<const uint8_t*>(data);
    out_->insert(out_->end(), p, p + n);
  }

 private:
  std::vector<uint8_t>* out_;
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  size_t remaining() const { return size_ - offset_; }
  template <typename T>
  bool get(T* value) {
    if (remaining() < sizeof(T)) return false;
    std::memcpy(value, data_ + offset_, sizeof(T));
    offset_ += sizeof(T);
    return true;
  }
  bool getTime(double* t) {
    uint32_t sec = 0, nsec = 0;
    if (!get(&sec) || !get(&nsec)) return false;
    *t = sec + nsec * 1e-9;
    return true;
  }
  bool getBytes(size_t n, std::string* out) {
    if (remaining() < n) return false;
    out->assign(reinterpret_cast<const char*>(data_ + offset_), n);
    offset_ += n;
    return true;
  }
  // uint32 length, then that many bytes; false if they are not all there.
  bool getString(std::string* out) {
    uint32_t n = 0;
    return get(&n) && getBytes(n, out);
  }
  bool getByteArray(std::vector<uint8_t>* out) {
    uint32_t n = 0;
    if (!get(&n) || remaining() < n) return false;
    out->assign(data_ + offset_, data_ + offset_ + n);
    offset_ += n;
    return true;
  }
  const uint8_t* cursor() const { return data_ + offset_; }
  void skip(size_t n) { offset_ += n; }

 private:
  const uint8_t* data_;
  size_t size_;
  size_t offset_ = 0;
};

}  // namespace wire
}  // namespace e2vins
