#include "harness/progress.h"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace tsao::harness {

Progress::Progress(std::string label, int total, bool enabled)
    : label_(std::move(label)),
      total_(total),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

void Progress::update(int done) {
  if (!enabled_ || total_ <= 0) {
    return;
  }
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double left = done > 0 ? elapsed / done * (total_ - done) : 0.0;
  if (tty_) {
    const int width = 30;
    int filled = done * width / total_;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(width - filled), '.');
    fmt::print(stderr, "\r{} [{}] {}/{}  {:.1f} s elapsed, ~{:.0f} s left ", label_, bar, done, total_, elapsed,
               left);
    std::fflush(stderr);
    return;
  }
  int decile = done * 10 / total_;
  if (decile != lastDecile_) {
    lastDecile_ = decile;
    fmt::print(stderr, "{}: {}/{} ({:.1f} s elapsed, ~{:.0f} s left)\n", label_, done, total_, elapsed, left);
  }
}

void Progress::finish() {
  if (enabled_ && tty_) {
    fmt::print(stderr, "\n");
  }
}

}  // namespace tsao::harness
