#include "snnctrl/covariance_memo.hpp"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <map>
#include <mutex>

namespace snnctrl::covariance_memo {

namespace {

struct Entry {
  std::shared_ptr<const CovarianceTrack> track;
  unsigned long last_use = 0;
};

struct Registry {
  std::mutex mutex;
  std::map<std::string, Entry> entries;
  std::size_t max_bytes = 0, bytes = 0;
  unsigned long clock = 0;
  std::atomic<bool> on{false};
  std::atomic<long> read{0}, computed{0};
};

Registry& registry() {
  static Registry r;
  return r;
}

// Drops the least recently used records until `extra` more bytes fit (caller holds the lock).
void make_room(Registry& r, std::size_t extra) {
  while (!r.entries.empty() && r.bytes + extra > r.max_bytes) {
    auto oldest = r.entries.begin();
    for (auto it = r.entries.begin(); it != r.entries.end(); ++it)
      if (it->second.last_use < oldest->second.last_use) oldest = it;
    r.bytes -= oldest->second.track->bytes();
    r.entries.erase(oldest);
  }
}

}  // namespace

void configure(std::size_t max_bytes) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  r.max_bytes = max_bytes;
  if (max_bytes == 0) {
    r.entries.clear();
    r.bytes = 0;
  } else {
    make_room(r, 0);
  }
  r.on = max_bytes > 0;
}

bool enabled() { return registry().on.load(std::memory_order_relaxed); }

std::shared_ptr<const CovarianceTrack> find(const std::string& key) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.entries.find(key);
  if (it == r.entries.end()) return nullptr;
  it->second.last_use = ++r.clock;
  return it->second.track;
}

void publish(const std::string& key, std::shared_ptr<const CovarianceTrack> track) {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  if (!r.on || !track || track->steps() == 0 || track->bytes() > r.max_bytes) return;
  auto it = r.entries.find(key);
  if (it != r.entries.end()) {
    if (it->second.track->steps() >= track->steps()) return;
    r.bytes -= it->second.track->bytes();
    r.entries.erase(it);
  }
  make_room(r, track->bytes());
  r.bytes += track->bytes();
  r.entries[key] = Entry{std::move(track), ++r.clock};
}

void count(long read_steps, long computed_steps) {
  Registry& r = registry();
  r.read.fetch_add(read_steps, std::memory_order_relaxed);
  r.computed.fetch_add(computed_steps, std::memory_order_relaxed);
}

CovarianceMemoStats stats() {
  Registry& r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  CovarianceMemoStats s;
  s.read_steps = r.read.load();
  s.computed_steps = r.computed.load();
  s.tracks = static_cast<long>(r.entries.size());
  s.bytes = r.bytes;
  return s;
}

}  // namespace snnctrl::covariance_memo

namespace snnctrl {

namespace {

bool same_bits(const Mat& a, const double* b, long n) {
  return a.rows() == n && a.cols() == n && std::memcmp(a.data(), b, sizeof(double) * n * n) == 0;
}

void append(std::vector<double>& to, const Mat& m) { to.insert(to.end(), m.data(), m.data() + m.size()); }

}  // namespace

void CovarianceCursor::start(std::string key, const Mat& P0, long reserve) {
  finish();
  key_ = std::move(key);
  own_ = CovarianceTrack{};
  pos_ = 0;
  reading_ = false;
  active_ = covariance_memo::enabled();
  track_ = active_ ? covariance_memo::find(key_) : nullptr;
  if (track_ && !same_bits(P0, track_->P.data(), track_->n)) track_ = nullptr;
  recording_ = active_ && !track_;
  if (recording_) {
    own_.n = P0.rows();
    own_.P.reserve(static_cast<std::size_t>(std::max(0L, reserve) + 1) * P0.size());
    append(own_.P, P0);
  }
}

bool CovarianceCursor::read_gain_from_track(const Mat& P, Mat& K) {
  const long n = track_->n, m = track_->m;
  if (!same_bits(P, track_->P.data() + pos_ * n * n, n)) {
    stop();
    return false;
  }
  if (pos_ < track_->steps()) {
    K.resize(n, m);
    std::memcpy(K.data(), track_->K.data() + pos_ * n * m, sizeof(double) * n * m);
    reading_ = true;
    return true;
  }
  // The record ends here, in step with it: go on recording from a copy of it.
  own_ = *track_;
  track_ = nullptr;
  recording_ = true;
  return false;
}

void CovarianceCursor::read_next(Mat& P) {
  const long n = track_->n;
  P.resize(n, n);
  std::memcpy(P.data(), track_->P.data() + (pos_ + 1) * n * n, sizeof(double) * n * n);
  ++pos_;
  ++read_;
  reading_ = false;
}

void CovarianceCursor::record_step(const Mat& K, const Mat& P_next) {
  if (!recording_) {
    ++computed_;
    return;
  }
  if (own_.m == 0) {
    own_.m = K.cols();
    own_.K.reserve(own_.P.capacity() / static_cast<std::size_t>(own_.n) * static_cast<std::size_t>(own_.m));
  }
  if (K.rows() != own_.n || K.cols() != own_.m || P_next.rows() != own_.n || P_next.cols() != own_.n) {
    stop();
    return;
  }
  append(own_.K, K);
  append(own_.P, P_next);
  ++pos_;
  ++computed_;
}

void CovarianceCursor::stop() {
  active_ = recording_ = reading_ = false;
  track_ = nullptr;
  own_ = CovarianceTrack{};
}

void CovarianceCursor::end() {
  finish();
  stop();
}

void CovarianceCursor::finish() {
  if (read_ || computed_) covariance_memo::count(read_, computed_);
  read_ = computed_ = 0;
  if (recording_ && own_.steps() > 0) {
    try {
      covariance_memo::publish(key_, std::make_shared<const CovarianceTrack>(std::move(own_)));
    } catch (...) {  // out of memory: the memo is an optimisation, the run is unaffected
    }
  }
  own_ = CovarianceTrack{};
  recording_ = false;
}

}  // namespace snnctrl
