#include "harness/io/progress.h"

#include <unistd.h>

#include <cstdio>
#include <map>

#include <fmt/format.h>

namespace tsao::harness {

std::optional<double> secondsLeft(const std::vector<int>& kinds, const std::vector<double>& seconds) {
  struct Mean {
    double sum = 0.0;
    int count = 0;
  };
  std::map<int, Mean> measured;
  for (std::size_t i = 0; i < seconds.size() && i < kinds.size(); ++i) {
    measured[kinds[i]].sum += seconds[i];
    measured[kinds[i]].count += 1;
  }
  double left = 0.0;
  for (std::size_t i = seconds.size(); i < kinds.size(); ++i) {
    const auto it = measured.find(kinds[i]);
    if (it == measured.end()) {
      return std::nullopt;
    }
    left += it->second.sum / it->second.count;
  }
  return left;
}

Progress::Progress(std::string label, std::vector<int> kinds, bool enabled)
    : label_(std::move(label)),
      kinds_(std::move(kinds)),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_(start_) {}

Progress::Progress(std::string label, int total, bool enabled)
    : Progress(std::move(label), std::vector<int>(static_cast<std::size_t>(std::max(total, 0)), 0), enabled) {}

void Progress::update(int done) {
  const auto now = std::chrono::steady_clock::now();
  const int total = static_cast<int>(kinds_.size());
  if (done > static_cast<int>(seconds_.size()) && done <= total) {
    const double share =
        std::chrono::duration<double>(now - last_).count() / (done - static_cast<int>(seconds_.size()));
    seconds_.resize(static_cast<std::size_t>(done), share);
    last_ = now;
  }
  if (!enabled_ || total <= 0) {
    return;
  }
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::optional<double> left = secondsLeft(kinds_, seconds_);
  const std::string eta = left ? fmt::format("~{:.0f} s left", *left) : std::string("estimating the time left");
  if (tty_) {
    const int width = 30;
    const int filled = done * width / total;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.append(static_cast<std::size_t>(width - filled), '.');
    fmt::print(stderr, "\r{} [{}] {}/{}  {:.1f} s elapsed, {} ", label_, bar, done, total, elapsed, eta);
    std::fflush(stderr);
    return;
  }
  const int decile = done * 10 / total;
  if (decile != lastDecile_) {
    lastDecile_ = decile;
    fmt::print(stderr, "{}: {}/{} ({:.1f} s elapsed, {})\n", label_, done, total, elapsed, eta);
  }
}

void Progress::finish() {
  if (enabled_ && tty_) {
    fmt::print(stderr, "\n");
  }
}

}  // namespace tsao::harness
