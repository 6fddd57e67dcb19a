// Byte buffers for saving and restoring engine state (FMU get/set/serialise state).
// Values are stored as raw bytes, so a restored run continues bit for bit.
#pragma once
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "snnctrl/types.hpp"

namespace snnctrl {

class ByteWriter {
 public:
  template <class T>
  void raw(const T& v) {
    const char* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  void put(double v) { raw(v); }
  void put(long v) { raw(v); }
  void put(const Mat& m) {
    raw(static_cast<std::int64_t>(m.rows()));
    raw(static_cast<std::int64_t>(m.cols()));
    bytes_.append(reinterpret_cast<const char*>(m.data()), sizeof(double) * m.size());
  }
  void put(const Vec& v) { put(Mat(v)); }
  void put(const std::array<std::uint64_t, 4>& a) { raw(a); }
  void put(const std::vector<int>& v) {
    raw(static_cast<std::int64_t>(v.size()));
    bytes_.append(reinterpret_cast<const char*>(v.data()), sizeof(int) * v.size());
  }
  void put(const std::vector<char>& v) {
    raw(static_cast<std::int64_t>(v.size()));
    bytes_.append(v.data(), v.size());
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  ByteReader(const char* data, size_t size) : p_(data), end_(data + size) {}
  template <class T>
  void raw(T& v) {
    need(sizeof(T));
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
  }
  void get(double& v) { raw(v); }
  void get(long& v) { raw(v); }
  void get(Mat& m) {
    std::int64_t r = 0, c = 0;
    raw(r);
    raw(c);
    if (r < 0 || c < 0) throw InvalidArgument("state", "corrupt matrix header");
    need(sizeof(double) * static_cast<size_t>(r * c));
    m.resize(r, c);
    std::memcpy(m.data(), p_, sizeof(double) * r * c);
    p_ += sizeof(double) * r * c;
  }
  void get(Vec& v) {
    Mat m;
    get(m);
    v = Eigen::Map<Vec>(m.data(), m.size());
  }
  void get(std::array<std::uint64_t, 4>& a) { raw(a); }
  void get(std::vector<int>& v) {
    std::int64_t n = 0;
    raw(n);
    if (n < 0) throw InvalidArgument("state", "corrupt list header");
    need(sizeof(int) * static_cast<size_t>(n));
    v.resize(n);
    std::memcpy(v.data(), p_, sizeof(int) * n);
    p_ += sizeof(int) * n;
  }
  void get(std::vector<char>& v) {
    std::int64_t n = 0;
    raw(n);
    if (n < 0) throw InvalidArgument("state", "corrupt list header");
    need(static_cast<size_t>(n));
    v.assign(p_, p_ + n);
    p_ += n;
  }
  bool done() const { return p_ == end_; }

 private:
  void need(size_t n) {
    if (static_cast<size_t>(end_ - p_) < n) throw InvalidArgument("state", "buffer too short");
  }
  const char* p_;
  const char* end_;
};

}  // namespace snnctrl
