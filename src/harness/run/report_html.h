// report.html: one self-contained page (images as data URIs, plots as inline SVG, no network)
// that shows a run: stills, debug views, metric plots over frames, the comparison table and an
// animation.
#ifndef TSAO_HARNESS_REPORT_HTML_H
#define TSAO_HARNESS_REPORT_HTML_H

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tsao/cpu.h"

namespace tsao::harness {

struct ReportImage {
  std::string caption;
  const Image* image = nullptr;  // null or empty: left out
  bool heat = false;             // an error map: [0, 0.25] on a colour ramp instead of grey
};

struct ReportPage {
  const nlohmann::json* comparison = nullptr;  // compare.json's content
  std::vector<ReportImage> stills;
  std::vector<ReportImage> debugViews;
  int stillFrame = 0;
  // The frame under the fastest camera (of those with a reference and the truth): output,
  // reference and truth side by side, where smear and beading show. Empty: no such frame.
  std::vector<ReportImage> motionStills;
  int motionFrame = -1;
  double motionSpeed = 0.0;  // mean screen speed of the static surfaces there, pixels a frame
  const std::vector<std::vector<std::uint8_t>>* animation = nullptr;  // 8-bit grey frames
  int animationWidth = 0;
  int animationHeight = 0;
  std::string animationCaption;
};

// The page as text.
std::string reportHtml(const ReportPage& page);

// Writes it; fails with a message naming the path.
Status writeReportHtml(const std::filesystem::path& path, const ReportPage& page);

}  // namespace tsao::harness

#endif
