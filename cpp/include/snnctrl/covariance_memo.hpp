// A process-wide record of the filters' data-independent covariance sequences.
//
// The Kalman and MSIF gains depend on the covariance alone, and the covariance on the
// model, the noise and the gains, never on a measurement. A sweep runs the same filter on
// many seeds (and many networks), so every run of one configuration computes the same
// sequence P_0, K_0, P_1, K_1, ... The memo keeps that sequence from the first run and
// lets the later runs read it: a step is taken from the record only when the filter's P
// equals the record's P at that step bit for bit, so a read step is exactly the step the
// filter would compute (Estimator::covariance_gain / covariance_advance).
//
// Off by default (a single run, a benchmark or a peer comparison computes every step);
// `snnctrl reproduce`'s workers switch it on. Bounded: the least recently used records
// are dropped beyond the byte limit. Thread-safe; a record is immutable once published.
#pragma once
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "snnctrl/types.hpp"

namespace snnctrl {

struct CovarianceTrack {
  long n = 0, m = 0;      // state and measurement dimensions
  std::vector<double> P;  // P_0 .. P_steps, n x n each, column-major
  std::vector<double> K;  // K_0 .. K_{steps-1}, n x m each
  long steps() const { return n > 0 ? static_cast<long>(K.size()) / (n * m) : 0; }
  std::size_t bytes() const { return (P.size() + K.size()) * sizeof(double); }
};

struct CovarianceMemoStats {
  long read_steps = 0;      // steps taken from a record
  long computed_steps = 0;  // steps computed with the memo on (first runs, misses)
  long tracks = 0;
  std::size_t bytes = 0;
};

namespace covariance_memo {

// 0 switches the memo off and drops every record; otherwise the byte limit.
void configure(std::size_t max_bytes);
bool enabled();
// The record of a configuration key, or null.
std::shared_ptr<const CovarianceTrack> find(const std::string& key);
// Keeps the longer of the stored and the offered record; evicts beyond the limit.
void publish(const std::string& key, std::shared_ptr<const CovarianceTrack> track);
void count(long read_steps, long computed_steps);
CovarianceMemoStats stats();

}  // namespace covariance_memo

// One filter's place in the memo. From P0 it reads the steps of the record of its key
// while its P matches the record's bit for bit, and records the steps it computes; the
// record it made is published when the filter starts again, is reset or destroyed, or its
// P is set from outside (a loaded state), if it is longer than the stored one.
class CovarianceCursor {
 public:
  CovarianceCursor() = default;
  CovarianceCursor(const CovarianceCursor&) = default;
  CovarianceCursor& operator=(const CovarianceCursor&) = default;
  ~CovarianceCursor() { finish(); }

  // A new sequence from P0 (nothing happens while the memo is off); reserve: its expected
  // steps.
  void start(std::string key, const Mat& P0, long reserve);
  // The step's gain from the record when it holds this step and P is its P. (Inline
  // tests first: with the memo off, the filter's every step passes here.)
  bool read_gain(const Mat& P, Mat& K) {
    reading_ = false;
    return active_ && track_ && read_gain_from_track(P, K);
  }
  // After read_gain succeeded: the record's next P.
  void read_next(Mat& P);
  // After a computed step: its gain and the new P.
  void record(const Mat& K, const Mat& P_next) {
    if (active_) record_step(K, P_next);
  }
  // Publishes what was recorded; then neither reads nor records until start() (a reset,
  // or a P set from outside).
  void end();
  bool reading() const { return reading_; }

 private:
  bool read_gain_from_track(const Mat& P, Mat& K);
  void record_step(const Mat& K, const Mat& P_next);
  void finish();
  void stop();
  std::string key_;
  std::shared_ptr<const CovarianceTrack> track_;
  CovarianceTrack own_;  // this filter's sequence from P0 (a copy of the record's steps it read, then its own)
  long pos_ = 0, read_ = 0, computed_ = 0;
  bool active_ = false, recording_ = false, reading_ = false;
};

}  // namespace snnctrl
