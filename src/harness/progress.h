// A progress bar on stderr for long runs: redrawn in place on a terminal, one line per 10%
// otherwise (logs, CI).
#ifndef TSAO_HARNESS_PROGRESS_H
#define TSAO_HARNESS_PROGRESS_H

#include <chrono>
#include <string>

namespace tsao::harness {

class Progress {
 public:
  Progress(std::string label, int total, bool enabled);
  void update(int done);
  void finish();

 private:
  std::string label_;
  int total_;
  bool enabled_;
  bool tty_;
  int lastDecile_ = -1;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace tsao::harness

#endif
