#pragma once
// The evaluation journal of `optimize --checkpoint/--resume`: every objective
// evaluation (x, the value and any requirement margins, as exact hex floats)
// appended and flushed as it
// happens. Because the search is deterministic (same seed, settings and common
// random numbers give the same sequence of points), a resumed search replays
// the journal instead of simulating and continues where it ends: a run killed
// at any moment and resumed ends with exactly the uninterrupted result.
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "stplace/optimizer/optimizer.hpp"
#include "stplace/problem/files.hpp"

namespace stplace {

class EvaluationJournal {
 public:
  /// A new journal (an existing file is replaced). `fingerprint` identifies the
  /// problem and the settings (a SHA-256 of the resolved problem).
  static EvaluationJournal create(const std::string& path, const std::string& fingerprint);
  /// An existing journal to replay, then extend. Throws InputError when the file is
  /// not a journal or was made from a different problem or settings.
  static EvaluationJournal resume(const std::string& path, const std::string& fingerprint);

  /// The journalled value for the next evaluation when it is still being replayed;
  /// throws InputError if x differs from the journalled x (the run diverged).
  std::optional<Measurement> replay(std::span<const double> x);
  /// Appends one evaluation and flushes it to the file; throws std::runtime_error (naming
  /// the file and the reason) when the write fails: the search stops there.
  void append(std::span<const double> x, const Measurement& measured);

  std::size_t replayed() const { return next_; }
  std::size_t recorded() const { return entries_.size(); }

 private:
  EvaluationJournal() = default;
  struct Entry {
    std::vector<double> x;
    Measurement measured;
  };
  std::string path_;
  std::optional<LineJournal> file_;
  std::vector<Entry> entries_;
  std::size_t next_ = 0;
};

}  // namespace stplace
