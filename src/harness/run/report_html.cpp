#include "harness/run/report_html.h"
#include "harness/io/file_bytes.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "harness/io/image_io.h"

namespace tsao::harness {
namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// Black -> red -> yellow -> white over [0, 0.25].
std::vector<std::uint8_t> heatRgb(const Image& image) {
  std::vector<std::uint8_t> rgb(image.pixels.size() * 3);
  for (std::size_t i = 0; i < image.pixels.size(); ++i) {
    const float t = std::clamp(image.pixels[i] / 0.25f, 0.0f, 1.0f) * 3.0f;
    const float r = std::clamp(t, 0.0f, 1.0f);
    const float g = std::clamp(t - 1.0f, 0.0f, 1.0f);
    const float b = std::clamp(t - 2.0f, 0.0f, 1.0f);
    rgb[3 * i] = static_cast<std::uint8_t>(std::lround(r * 255.0f));
    rgb[3 * i + 1] = static_cast<std::uint8_t>(std::lround(g * 255.0f));
    rgb[3 * i + 2] = static_cast<std::uint8_t>(std::lround(b * 255.0f));
  }
  return rgb;
}

std::string figure(const ReportImage& im, int index) {
  if (im.image == nullptr || im.image->pixels.empty()) {
    return "";
  }
  const std::string png = im.heat ? encodePng(heatRgb(*im.image), im.image->width, im.image->height, 3)
                                  : encodePng(toGrey8(*im.image), im.image->width, im.image->height, 1);
  return fmt::format(
      "<figure><img id=\"still{}\" alt=\"{}\" src=\"data:image/png;base64,{}\"><figcaption>{}</figcaption></figure>\n",
      index, escape(im.caption), base64(png), escape(im.caption));
}

std::string colour(std::size_t i, std::size_t n) {
  return fmt::format("hsl({:.0f},70%,{}%)",
                     360.0 * static_cast<double>(i) / static_cast<double>(std::max<std::size_t>(n, 1)),
                     i % 2 == 0 ? 38 : 52);
}

// One metric over frames, every configuration a line (points where the metric is sparse).
std::string plot(const nlohmann::json& configs, const std::string& key, const std::string& title, int frames) {
  const double w = 640.0;
  const double h = 200.0;
  const double left = 56.0;
  const double bottom = 24.0;
  double top = 0.0;
  for (const auto& c : configs) {
    for (const auto& f : c["per_frame"]) {
      if (f.contains(key) && f[key].is_number()) {
        top = std::max(top, f[key].get<double>());
      }
    }
  }
  if (top <= 0.0) {
    return fmt::format("<div class=\"plot\"><h3>{}</h3><p>No values in this run.</p></div>\n", escape(title));
  }
  top *= 1.1;
  auto xOf = [&](int frame) { return left + (w - left - 8.0) * frame / std::max(1, frames - 1); };
  auto yOf = [&](double v) { return 8.0 + (h - bottom - 8.0) * (1.0 - v / top); };
  std::string svg =
      fmt::format("<svg viewBox=\"0 0 {} {}\" width=\"{}\" height=\"{}\" role=\"img\" aria-label=\"{}\">\n", w, h, w, h,
                  escape(title));
  svg += fmt::format(
      "<line x1=\"{0}\" y1=\"8\" x2=\"{0}\" y2=\"{1}\" class=\"axis\"/><line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" "
      "y2=\"{1}\" class=\"axis\"/>\n",
      left, h - bottom, w - 8.0);
  for (int i = 0; i <= 4; ++i) {
    const double v = top * i / 4.0;
    svg += fmt::format("<text x=\"{}\" y=\"{:.1f}\" class=\"tick\" text-anchor=\"end\">{:.3g}</text>\n", left - 4.0,
                       yOf(v) + 4.0, v);
  }
  for (int f = 0; f < frames; f += std::max(1, frames / 8)) {
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" class=\"tick\" text-anchor=\"middle\">{}</text>\n", xOf(f), h - 6.0,
                       f);
  }
  const auto& first = configs[0]["per_frame"];
  for (const auto& f : first) {
    if (f["cut"].get<bool>() && f["frame"].get<int>() > 0) {
      svg += fmt::format("<line x1=\"{0:.1f}\" y1=\"8\" x2=\"{0:.1f}\" y2=\"{1}\" class=\"cut\"/>\n",
                         xOf(f["frame"].get<int>()), h - bottom);
    }
  }
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const std::string col = colour(c, configs.size());
    std::string path;
    int count = 0;
    for (const auto& f : configs[c]["per_frame"]) {
      if (f.contains(key) && f[key].is_number()) {  // sparse series are joined across their gaps
        path += fmt::format("{}{:.1f},{:.1f} ", count == 0 ? "M" : "L", xOf(f["frame"].get<int>()),
                            yOf(f[key].get<double>()));
        ++count;
      }
    }
    svg += fmt::format("<path d=\"{}\" stroke=\"{}\" class=\"series\"><title>{}</title></path>\n", path, col,
                       escape(configs[c]["name"].get<std::string>()));
    if (count < frames) {  // not every frame has a value: mark the ones that do
      for (const auto& f : configs[c]["per_frame"]) {
        if (f.contains(key) && f[key].is_number()) {
          svg += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"2.5\" fill=\"{}\"/>\n",
                             xOf(f["frame"].get<int>()), yOf(f[key].get<double>()), col);
        }
      }
    }
  }
  svg += "</svg>\n";
  return fmt::format("<div class=\"plot\"><h3>{}</h3>\n{}</div>\n", escape(title), svg);
}

std::string cell(const nlohmann::json& v, const char* format, bool best) {
  if (!v.is_number()) {
    return "<td>-</td>";
  }
  return fmt::format("<td{}>{}</td>", best ? " class=\"best\"" : "",
                     fmt::format(fmt::runtime(format), v.get<double>()));
}

struct Column {
  const char* key;
  const char* title;
  const char* format;
  bool lowerIsBetter;
};

constexpr Column kColumns[] = {
    {"taps_per_pixel", "taps / px", "{:.2f}", true},
    {"ms_per_frame", "ms / frame", "{:.2f}", true},
    {"rmse_converged", "RMSE vs converged", "{:.4f}", true},
    {"rmse_raytraced", "RMSE vs ray-traced obscurance", "{:.4f}", true},
    {"rmse_raytraced_visibility", "RMSE vs ray-traced visibility", "{:.4f}", true},
    {"rmse_thin_visibility", "RMSE vs visibility behind thin occluders", "{:.4f}", true},
    {"surface_normal_error_deg", "surface normal vs true bent normal (deg)", "{:.2f}", true},
    {"bent_normal_error_deg", "bent normal estimate vs true (deg)", "{:.2f}", true},
    {"flicker", "flicker", "{:.4f}", true},
    {"stability", "stability (change at still points)", "{:.4f}", true},
    {"young_error", "error at history ages 0-2", "{:.4f}", true},
    {"young_error_raytraced", "error vs ray-traced at ages 0-2", "{:.4f}", true},
    {"ghosting", "ghosting", "{:.4f}", true},
    {"disocclusion_error", "disocclusion error", "{:.4f}", true},
    {"far_error", "error far from movers", "{:.4f}", true},
    {"far_history_weight", "history weight far from movers", "{:.3f}", false},
    {"convergence_frames", "convergence half-life (frames)", "{:.1f}", true},
    {"convergence_gain", "convergence gain", "{:.2f}", false},
    {"lag", "lag", "{:.3f}", true},
    {"lag_raytraced", "lag vs ray-traced", "{:.3f}", true},
};

std::string table(const nlohmann::json& configs) {
  std::string t = "<table><thead><tr><th>configuration</th>";
  for (const Column& c : kColumns) {
    t += fmt::format("<th>{}</th>", c.title);
  }
  t += "</tr></thead><tbody>\n";
  std::vector<double> best(std::size(kColumns));
  for (std::size_t i = 0; i < std::size(kColumns); ++i) {
    best[i] = kColumns[i].lowerIsBetter ? 1e300 : -1e300;
  }
  for (const auto& cfg : configs) {
    for (std::size_t i = 0; i < std::size(kColumns); ++i) {
      const auto& v = cfg["summary"][kColumns[i].key];
      if (v.is_number()) {
        best[i] = kColumns[i].lowerIsBetter ? std::min(best[i], v.get<double>()) : std::max(best[i], v.get<double>());
      }
    }
  }
  for (const auto& cfg : configs) {
    // A configuration handed a guard band says so beside its name (compare.json's guard_band).
    const int band = cfg.value("guard_band", 0);
    t += fmt::format("<tr><th>{}{}</th>", escape(cfg["name"].get<std::string>()),
                     band > 0 ? fmt::format(" <small>(band {} px)</small>", band) : std::string());
    for (std::size_t i = 0; i < std::size(kColumns); ++i) {
      const auto& v = cfg["summary"][kColumns[i].key];
      const bool isBest = configs.size() > 1 && v.is_number() && v.get<double>() == best[i];
      t += cell(v, kColumns[i].format, isBest);
    }
    t += "</tr>\n";
  }
  t += "</tbody></table>\n";
  return t;
}

// The convergence curves: each configuration's RMSE against the converged reference at ages
// 0, 1, 2, 4, 8, 16 frames of the surface points that stayed visible that long.
std::string convergencePlot(const nlohmann::json& configs) {
  const char* ages[] = {"0", "1", "2", "4", "8", "16"};
  double top = 0.0;
  for (const auto& c : configs) {
    if (!c["summary"].contains("convergence_curve")) {
      continue;
    }
    for (const char* a : ages) {
      const auto& v = c["summary"]["convergence_curve"][a];
      top = v.is_number() ? std::max(top, v.get<double>()) : top;
    }
  }
  if (top <= 0.0) {
    return "";
  }
  top *= 1.1;
  const double w = 420.0;
  const double h = 200.0;
  const double left = 56.0;
  const double bottom = 24.0;
  auto xOf = [&](int k) { return left + (w - left - 12.0) * k / 5.0; };
  auto yOf = [&](double v) { return 8.0 + (h - bottom - 8.0) * (1.0 - v / top); };
  std::string svg = fmt::format(
      "<svg viewBox=\"0 0 {0} {1}\" width=\"{0}\" height=\"{1}\" role=\"img\" aria-label=\"convergence\">\n", w, h);
  svg += fmt::format(
      "<line x1=\"{0}\" y1=\"8\" x2=\"{0}\" y2=\"{1}\" class=\"axis\"/><line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" "
      "y2=\"{1}\" class=\"axis\"/>\n",
      left, h - bottom, w - 8.0);
  for (int i = 0; i <= 4; ++i) {
    svg += fmt::format("<text x=\"{}\" y=\"{:.1f}\" class=\"tick\" text-anchor=\"end\">{:.3g}</text>\n", left - 4.0,
                       yOf(top * i / 4.0) + 4.0, top * i / 4.0);
  }
  for (int k = 0; k < 6; ++k) {
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{}\" class=\"tick\" text-anchor=\"middle\">{}</text>\n", xOf(k), h - 6.0,
                       ages[k]);
  }
  for (std::size_t c = 0; c < configs.size(); ++c) {
    const auto& s = configs[c]["summary"];
    if (!s.contains("convergence_curve")) {
      continue;
    }
    std::string path;
    for (int k = 0; k < 6; ++k) {
      const auto& v = s["convergence_curve"][ages[k]];
      if (v.is_number()) {
        path += fmt::format("{}{:.1f},{:.1f} ", path.empty() ? "M" : "L", xOf(k), yOf(v.get<double>()));
      }
    }
    svg += fmt::format("<path d=\"{}\" stroke=\"{}\" class=\"series\"><title>{}</title></path>\n", path,
                       colour(c, configs.size()), escape(configs[c]["name"].get<std::string>()));
  }
  svg += "</svg>\n";
  return "<div class=\"plot\"><h3>Convergence: RMSE vs converged reference by frames since a surface appeared (the "
         "same points at every age)</h3>\n" +
         svg + "</div>\n";
}

// One line on where the frames came from (report.json's `source`, docs/REPORT.md).
std::string sourceSummary(const nlohmann::json& s) {
  const std::string kind = s.value("kind", "");
  if (kind == "capture") {
    return fmt::format("engine capture {} ({}x{}, {} frames{}{}{})", s.value("folder", ""), s.value("width", 0),
                       s.value("height", 0), s.value("frames", 0), s.value("source", "").empty() ? "" : ", from ",
                       s.value("source", ""),
                       s.value("has_normals", false) ? ", with normals" : ", normals from depth");
  }
  if (kind == "gltf") {
    const nlohmann::json& sc = s["scene"];
    return fmt::format("glTF file {}: {} triangles, {} moving object(s) from the file, scale {}", s.value("file", ""),
                       sc.value("triangles", 0), sc.value("moving_objects", 0), sc.value("scale", 1.0));
  }
  return fmt::format("built-in scene {}", s.value("name", ""));
}

// What the shot (or the default rules) chose: the camera and the props.
std::string shotSummary(const nlohmann::json& shot) {
  std::string text = shot.value("shot", "");
  if (shot.contains("camera")) {
    const nlohmann::json& cam = shot["camera"];
    text += fmt::format("; camera: {}", cam.value("kind", ""));
    if (cam.contains("why")) {
      text += fmt::format(" ({})", cam["why"].get<std::string>());
    }
  }
  if (shot.contains("props")) {
    for (const auto& p : shot["props"]) {
      text += fmt::format("; prop '{}' ({}{}{})", p.value("name", ""), p.value("shape", ""),
                          p.contains("placement") ? ", " : "", p.value("placement", ""));
    }
  }
  if (shot.contains("cuts") && !shot["cuts"].empty()) {
    text += fmt::format("; cuts at {}", shot["cuts"].dump());
  }
  return text;
}

constexpr const char* kStyle = R"(
body { font-family: system-ui, sans-serif; margin: 24px; color: #222; background: #fafafa; max-width: 1400px; }
h1 { font-size: 1.5em; } h2 { margin-top: 1.6em; border-bottom: 1px solid #ccc; } h3 { font-size: 1em; margin: 0.2em 0; }
.grid { display: flex; flex-wrap: wrap; gap: 12px; }
figure { margin: 0; width: 320px; } figure img { width: 100%; border: 1px solid #bbb; }
figure.wide { width: auto; } figure.wide img { width: auto; max-width: 100%; }
figcaption { font-size: 0.85em; color: #555; }
table { border-collapse: collapse; font-size: 0.9em; } td, th { border: 1px solid #ccc; padding: 3px 8px; text-align: right; }
thead th { background: #eee; } tbody th { text-align: left; } td.best { background: #d8f0d8; font-weight: bold; }
.plot { background: white; border: 1px solid #ddd; padding: 6px; }
.axis { stroke: #444; } .cut { stroke: #c33; stroke-dasharray: 4 3; } .tick { font-size: 10px; fill: #555; }
.series { fill: none; stroke-width: 1.5; }
.legend span { display: inline-block; margin-right: 14px; font-size: 0.85em; } .legend i { display: inline-block; width: 14px; height: 4px; margin-right: 4px; vertical-align: middle; }
.meta td { text-align: left; }
)";

// Checks in the browser that every image decoded; the headless test reads these messages.
constexpr const char* kScript = R"(
window.addEventListener('error', function (e) { console.error('tsao-report-error: ' + e.message); });
window.addEventListener('load', function () {
  var bad = 0;
  document.querySelectorAll('img').forEach(function (img) {
    if (!img.complete || img.naturalWidth === 0) { bad++; console.error('tsao-report-error: image ' + img.id + ' did not decode'); }
  });
  if (bad === 0) { console.log('tsao-report-ok: ' + document.images.length + ' images'); }
});
)";

// The run's facts (backend, references, truth, source, shot, notes) and the metrics it could not have.
std::string metaSection(const nlohmann::json& c) {
  const nlohmann::json& configs = c["configs"];
  std::string html;
  html += "<table class=\"meta\">\n";
  auto row = [&html](const std::string& k, const std::string& v) {
    html += fmt::format("<tr><th>{}</th><td>{}</td></tr>\n", escape(k), escape(v));
  };
  row("backend", fmt::format("{} ({}), times from {}", c["backend"].get<std::string>(), c["device"].get<std::string>(),
                             c["timing"].get<std::string>()));
  row("converged reference",
      fmt::format("{} taps, every {} frame(s)", c["reference_taps"].get<int>(), c["reference_every"].get<int>()));
  if (c["truth_every"].get<int>() > 0) {
    row("ray-traced truth",
        fmt::format("{} cosine-weighted rays per pixel, every {} frames and the last; mean standard error {:.4f}",
                    c["truth_rays"].get<int>(), c["truth_every"].get<int>(),
                    c["truth_standard_error"].is_number() ? c["truth_standard_error"].get<double>() : 0.0));
  } else {
    const bool why = c.contains("unavailable_metrics") && c["unavailable_metrics"].contains("rmse_raytraced");
    row("ray-traced truth", why ? "not available: " + c["unavailable_metrics"]["rmse_raytraced"].get<std::string>()
                                : std::string("not computed in this run (--truth-every 0)"));
  }
  row("configurations", std::to_string(configs.size()));
  if (c.contains("source")) {
    const nlohmann::json& src = c["source"];
    row("source", sourceSummary(src));
    if (src.contains("shot")) {
      row("shot", shotSummary(src["shot"]));
    }
    if (src.contains("scene") && src["scene"].contains("notes")) {
      for (const auto& note : src["scene"]["notes"]) {
        row("note", note.get<std::string>());
      }
    }
  }
  html += "</table>\n";
  if (c.contains("unavailable_metrics") && !c["unavailable_metrics"].empty()) {
    html += "<h2>Metrics this run could not have</h2>\n<ul>\n";
    for (const auto& [metric, why] : c["unavailable_metrics"].items()) {
      html += fmt::format("<li><b>{}</b>: {}</li>\n", escape(metric), escape(why.get<std::string>()));
    }
    html += "</ul>\n";
  }
  return html;
}

// The stills, debug views, the frame under motion and the animation.
std::string imageSections(const ReportPage& page, const nlohmann::json& configs) {
  std::string html;
  html += fmt::format("<h2>Stills: frame {}, configuration '{}'</h2>\n<div class=\"grid\">\n", page.stillFrame,
                      escape(configs[0]["name"].get<std::string>()));
  int index = 0;
  for (const ReportImage& im : page.stills) {
    html += figure(im, index++);
  }
  html += "</div>\n<h2>Debug views (same frame)</h2>\n<div class=\"grid\">\n";
  for (const ReportImage& im : page.debugViews) {
    html += figure(im, index++);
  }
  html += "</div>\n";
  if (!page.motionStills.empty()) {
    html += fmt::format(
        "<h2>Under motion: frame {}, configuration '{}' (static surfaces move {:.1f} pixels a frame)</h2>\n"
        "<p>The frame with the fastest camera among those with a converged reference and the ray-traced truth: "
        "what a history does while the view moves (smear, beading, lag) shows here, beside what it should "
        "converge to. The crops, scaled up 4x, are of the worst contact shadow (the largest difference from "
        "the reference, weighted by how dark the reference is) and of the thinnest rail (the most pixels "
        "behind occluders thinner than 10 cm).</p>\n<div class=\"grid\">\n",
        page.motionFrame, escape(configs[0]["name"].get<std::string>()), page.motionSpeed);
    for (const ReportImage& im : page.motionStills) {
      html += figure(im, index++);
    }
    html += "</div>\n";
  }

  html += "<h2>Animation</h2>\n";
  const std::string gif = page.animation != nullptr && !page.animation->empty() && page.animationWidth > 0
                              ? encodeGreyGif(*page.animation, page.animationWidth, page.animationHeight, 3)
                              : std::string();
  if (!gif.empty()) {
    html += fmt::format(
        "<figure class=\"wide\"><img id=\"animation\" alt=\"animation\" "
        "src=\"data:image/gif;base64,{}\"><figcaption>{} "
        "(GIF encoded by giflib; no ffmpeg needed)</figcaption></figure>\n",
        base64(gif), escape(page.animationCaption));
  } else {
    html += "<p>No animation in this run.</p>\n";
  }

  return html;
}

}  // namespace

std::string reportHtml(const ReportPage& page) {
  const nlohmann::json& c = *page.comparison;
  const nlohmann::json& configs = c["configs"];
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n";
  html += fmt::format("<title>tsao report: {} {}x{}</title>\n<style>{}</style>\n<script>{}</script>\n</head><body>\n",
                      escape(c["scene"].get<std::string>()), c["width"].get<int>(), c["height"].get<int>(), kStyle,
                      kScript);
  html += fmt::format("<h1>tsao: {} at {}x{}, {} frames</h1>\n", escape(c["scene"].get<std::string>()),
                      c["width"].get<int>(), c["height"].get<int>(), c["frames"].get<int>());
  html += metaSection(c);
  html +=
      "<p>Metric definitions: docs/METRICS.md in the tsao repository. Lower is better in every column; the "
      "best value is green.</p>\n";

  html += "<h2>Comparison</h2>\n" + table(configs);
  html += convergencePlot(configs);
  html += "<p class=\"legend\">";
  for (std::size_t i = 0; i < configs.size(); ++i) {
    html += fmt::format("<span><i style=\"background:{}\"></i>{}</span>", colour(i, configs.size()),
                        escape(configs[i]["name"].get<std::string>()));
  }
  html += "</p>\n";

  html += imageSections(page, configs);

  html += "<h2>Metrics over frames</h2>\n<p>Dashed red lines: camera cuts (history reset).</p>\n<div class=\"grid\">\n";
  const int frames = c["frames"].get<int>();
  const std::pair<const char*, const char*> plots[] = {
      {"rmse_converged", "RMSE vs converged reference"},
      {"rmse_raytraced", "RMSE vs ray-traced obscurance"},
      {"rmse_raytraced_visibility", "RMSE vs ray-traced visibility"},
      {"rmse_thin_visibility", "RMSE vs visibility behind thin occluders"},
      {"flicker", "flicker"},
      {"stability", "stability (change at still points)"},
      {"ghosting", "ghosting"},
      {"disocclusion_error", "disocclusion error"},
      {"far_history_weight", "history weight far from movers"},
      {"ms", "effect ms per frame"},
  };
  for (const auto& [key, title] : plots) {
    html += plot(configs, key, title, frames);
  }
  html += "</div>\n</body></html>\n";
  return html;
}

Status writeReportHtml(const std::filesystem::path& path, const ReportPage& page) {
  return writeFileText(path, reportHtml(page));
}

}  // namespace tsao::harness
