// Byte buffers for saving and restoring engine state (FMU get/set/serialise state).
// Values are stored as raw bytes, so a restored run continues bit for bit. The reader
// trusts nothing: every length is checked against the bytes left (without overflow), and
// the *_like readers restore into an existing object only a value of its shape, finite,
// so that a corrupt or crafted state is an InvalidArgument("state", ...), never a crash.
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
  template <std::size_t N>
  void put(const std::array<std::uint64_t, N>& a) { raw(a); }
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
    if (r < 0 || c < 0 || (c > 0 && static_cast<std::uint64_t>(r) > left() / sizeof(double) / c))
      throw InvalidArgument("state", "corrupt matrix header");
    m.resize(r, c);
    copy_out(m.data(), sizeof(double) * static_cast<size_t>(r * c));
  }
  void get(Vec& v) {
    Mat m;
    get(m);
    v = Eigen::Map<Vec>(m.data(), m.size());
  }
  void get(std::array<std::uint64_t, 4>& a) { raw(a); }
  void get(std::vector<int>& v) {
    v.resize(count(sizeof(int)));
    copy_out(v.data(), sizeof(int) * v.size());
  }
  void get(std::vector<char>& v) {
    v.resize(count(1));
    copy_out(v.data(), v.size());
  }
  // A value for an existing object: the shape of `like`, every entry finite; `what`
  // names it in the message.
  void get_like(Mat& m, const Mat& like, const char* what) {
    Mat t;
    get(t);
    if (t.rows() != like.rows() || t.cols() != like.cols())
      throw InvalidArgument("state", std::string(what) + " has shape " + shape(t) + ", this instance has " + shape(like));
    if (!t.allFinite()) throw InvalidArgument("state", std::string(what) + " is not finite");
    m = std::move(t);
  }
  void get_like(Vec& v, const Vec& like, const char* what) {
    Mat t;
    get_like(t, Mat(like), what);
    v = Eigen::Map<Vec>(t.data(), t.size());
  }
  // A random stream's state: one or more xoshiro256** states of 4 words each, none of
  // which may be all zero.
  template <std::size_t N>
  void get_rng(std::array<std::uint64_t, N>& a, const char* what) {
    static_assert(N % 4 == 0, "xoshiro256** states are 4 words each");
    raw(a);
    for (std::size_t g = 0; g < N; g += 4)
      if ((a[g] | a[g + 1] | a[g + 2] | a[g + 3]) == 0)
        throw InvalidArgument("state", std::string(what) + ": all-zero generator state");
  }
  bool done() const { return p_ == end_; }

 private:
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  void need(size_t n) {
    if (left() < n) throw InvalidArgument("state", "buffer too short");
  }
  // An element count that fits the bytes left.
  size_t count(size_t element_size) {
    std::int64_t n = 0;
    raw(n);
    if (n < 0 || static_cast<std::uint64_t>(n) > left() / element_size) throw InvalidArgument("state", "corrupt list header");
    return static_cast<size_t>(n);
  }
  void copy_out(void* dst, size_t n) {
    need(n);
    if (n) std::memcpy(dst, p_, n);
    p_ += n;
  }
  static std::string shape(const Mat& m) { return std::to_string(m.rows()) + "x" + std::to_string(m.cols()); }
  const char* p_;
  const char* end_;
};

}  // namespace snnctrl
