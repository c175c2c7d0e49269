// A progress bar on stderr for long runs: redrawn in place on a terminal, one line per 10%
// otherwise (logs, CI), with an estimate of the time left.
#ifndef TSAO_HARNESS_PROGRESS_H
#define TSAO_HARNESS_PROGRESS_H

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace tsao::harness {

// The seconds left when the items before `done` took `seconds` each and item i costs like the
// other items of its class `kinds[i]` (a frame that also traces the truth costs many times one
// that does not, and frame 0 is one). No estimate while a class that is still to come has no
// finished item to measure it by: a guess from another class would be off by that ratio.
std::optional<double> secondsLeft(const std::vector<int>& kinds, const std::vector<double>& seconds);

class Progress {
 public:
  // `kinds`: one cost class per item (any small integers).
  Progress(std::string label, std::vector<int> kinds, bool enabled);
  Progress(std::string label, int total, bool enabled);
  // Items [0, done) are finished; the time since the last call is shared by the new ones.
  void update(int done);
  void finish();

 private:
  std::string label_;
  std::vector<int> kinds_;
  std::vector<double> seconds_;
  bool enabled_;
  bool tty_;
  int lastDecile_ = -1;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_;
};

}  // namespace tsao::harness

#endif
