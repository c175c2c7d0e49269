#include "harness/run/tune.h"
#include "harness/io/file_bytes.h"

#include <cmath>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "harness/run/run.h"

namespace tsao::harness {
namespace {

// How a constant's candidates are made from its current value in round r (0-based): additive
// steps of `step / 2^r` either way, or multiplicative factors `factor^(1 / 2^r)` either way.
struct ParamRule {
  const char* name;
  bool multiplicative;
  double step;  // additive step, or factor
};

constexpr ParamRule kRules[] = {
    {"lowVelocitySimilarity", false, 0.04},
    {"highVelocitySimilarity", false, 0.1},
    {"velocityScalar", true, 2.0},
    {"movingSamplesScalar", true, 2.0},
    {"movingSamplesMinSimilarity", false, 0.05},
    {"samplesSmoothing", false, 0.05},
    {"depthMinSimilarity", false, 0.05},
    {"intensity", true, 1.25},
    {"gtaoPower", false, 0.2},
    {"bitmaskThickness", true, 2.0},
    {"bitmaskDepthThickness", false, 0.05},
};

const ParamRule* ruleOf(const std::string& name) {
  for (const ParamRule& r : kRules) {
    if (name == r.name) {
      return &r;
    }
  }
  return nullptr;
}

double valueOf(const Settings& s, const std::string& name) { return std::stod(getSetting(s, name)); }

// Candidate settings for one constant: two values on each side of the current one, those the
// settings accept (validate), without repeats.
std::vector<Settings> candidatesOf(const Settings& current, const ParamRule& rule, int round) {
  const double v = valueOf(current, rule.name);
  const double scale = std::pow(0.5, round);
  std::vector<double> values;
  if (rule.multiplicative) {
    const double f = std::pow(rule.step, scale);
    values = {v / (f * f), v / f, v * f, v * f * f};
  } else {
    const double d = rule.step * scale;
    values = {v - 2 * d, v - d, v + d, v + 2 * d};
  }
  std::vector<Settings> out;
  for (double x : values) {
    Settings s = current;
    if (!setSetting(s, rule.name, fmt::format("{:.6g}", x)).ok() || !s.validate().ok()) {
      continue;
    }
    const double got = valueOf(s, rule.name);
    bool repeat = std::abs(got - v) < 1e-9;
    for (const Settings& o : out) {
      repeat = repeat || std::abs(valueOf(o, rule.name) - got) < 1e-9;
    }
    if (!repeat) {
      out.push_back(s);
    }
  }
  return out;
}

std::string sceneLabel(const SourceSpec& spec) {
  std::string label = spec.sceneFile.empty() ? spec.builtin : spec.sceneFile.filename().string();
  if (!spec.shotFile.empty()) {
    label += '@';  // two appends: GCC 12 sees a false -Wrestrict overlap in `label += "@" + name`
    label += spec.shotFile.filename().string();
  }
  return label;
}

std::optional<double> numberOf(const nlohmann::json& v) {
  return v.is_number() ? std::optional<double>(v.get<double>()) : std::nullopt;
}

TuneScores scoresOf(const nlohmann::json& summary, bool gtao) {
  return {numberOf(summary[gtao ? "rmse_raytraced_visibility" : "rmse_raytraced"]), numberOf(summary["flicker"]),
          numberOf(summary["ghosting"]), numberOf(summary["reference_darkening"])};
}

nlohmann::json scoresJson(const TuneScores& s) {
  auto j = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  return {{"error", j(s.error)}, {"flicker", j(s.flicker)}, {"ghosting", j(s.ghosting)}, {"darkening", j(s.darkening)}};
}

class Evaluator {
 public:
  Evaluator(const TuneOptions& o, std::vector<std::unique_ptr<FrameSource>>& sources, std::vector<std::string> labels)
      : o_(o), sources_(sources), labels_(std::move(labels)) {}

  // Every configuration on scene `i`'s frames, in one run; their scores in order.
  Status run(std::size_t i, const std::vector<Settings>& configs, std::vector<TuneScores>& out) {
    RunOptions r;
    r.width = o_.width;
    r.height = o_.height;
    r.frames = o_.frames;
    r.truthEvery = o_.truthEvery;
    r.writeImages = false;
    r.writeHtml = false;
    r.progress = false;
    r.out = o_.out / "runs" / fmt::format("{:02d}-{}", i, labels_[i]);
    for (std::size_t c = 0; c < configs.size(); ++c) {
      Settings s = configs[c];
      if (const auto radius = sources_[i]->effectRadius()) {
        s.radius = *radius;
      }
      r.configs.push_back({fmt::format("candidate-{}", c), s});
    }
    nlohmann::json report;
    nlohmann::json comparison;
    if (Status st = runSequence(r, *sources_[i], report, comparison); !st) {
      return st.within(fmt::format("scene {}", labels_[i]));
    }
    const bool gtao = slicedEstimator(configs.front().estimator);
    out.clear();
    for (const auto& c : comparison["configs"]) {
      out.push_back(scoresOf(c["summary"], gtao));
    }
    return {};
  }

 private:
  const TuneOptions& o_;
  std::vector<std::unique_ptr<FrameSource>>& sources_;
  std::vector<std::string> labels_;
};

nlohmann::json changedSettings(const Settings& base, const Settings& tuned) {
  nlohmann::json j = nlohmann::json::object();
  const nlohmann::json a = settingsJson(base);
  const nlohmann::json b = settingsJson(tuned);
  for (const auto& item : b.items()) {
    if (a[item.key()] != item.value()) {
      j[item.key()] = {{"from", a[item.key()]}, {"to", item.value()}};
    }
  }
  return j;
}

std::string fmtOr(const std::optional<double>& v) { return v ? fmt::format("{:.4f}", *v) : std::string("-"); }

// The Markdown summary: one table per scene set, base against tuned.
std::string markdownOf(const nlohmann::json& result) {
  std::string md = fmt::format("# tsao tune: {}\n\n", result["base"].get<std::string>());
  md += fmt::format(
      "Objective: per scene, the weighted mean of each metric's ratio to the base ({} x {}, {} x "
      "flicker, {} x ghosting), over the metrics the scene has; then the mean over scenes. "
      "Flicker and ghosting are compared per unit of each configuration's mean darkening "
      "(1 - AO of its converged reference), so a lighter intensity does not count as less "
      "flicker. Lower is better; the base is 1.\n\n",
      result["weights"]["error"].get<double>(), result["error_metric"].get<std::string>(),
      result["weights"]["flicker"].get<double>(), result["weights"]["ghosting"].get<double>());
  md += "Changed settings:";
  if (result["changed"].empty()) {
    md += " none\n\n";
  } else {
    md += "\n\n";
    for (const auto& item : result["changed"].items()) {
      md += fmt::format("- `{}`: {} -> {}\n", item.key(), item.value()["from"].dump(), item.value()["to"].dump());
    }
    md += "\n";
  }
  for (const char* set : {"train", "held_out"}) {
    const auto& rows = result["tables"][set];
    if (rows.empty()) {
      continue;
    }
    md += fmt::format(
        "## {}\n\n| scene | error base | error tuned | flicker base | flicker tuned | ghosting base | "
        "ghosting tuned | darkening base | darkening tuned | objective |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n",
        std::string(set) == "train" ? "Training scenes" : "Held-out scenes");
    for (const auto& r : rows) {
      auto v = [](const nlohmann::json& x) { return numberOf(x); };
      md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3f} |\n", r["scene"].get<std::string>(),
                        fmtOr(v(r["base"]["error"])), fmtOr(v(r["tuned"]["error"])), fmtOr(v(r["base"]["flicker"])),
                        fmtOr(v(r["tuned"]["flicker"])), fmtOr(v(r["base"]["ghosting"])),
                        fmtOr(v(r["tuned"]["ghosting"])), fmtOr(v(r["base"]["darkening"])),
                        fmtOr(v(r["tuned"]["darkening"])), r["objective"].get<double>());
    }
    md += fmt::format("\nMean objective: {:.3f}\n\n", result["objective"][set].get<double>());
  }
  return md;
}

}  // namespace

// The weighted mean of the ratios to the base over the metrics both have (base values of 0
// are skipped: nothing to improve on). Flicker and ghosting are differences of AO values, so
// they shrink with the intensity (or grow with GTAO's power) whatever the filter does: their
// ratios are taken per unit of each configuration's own darkening. The error is against the
// ray-traced truth, which does not move with the intensity, so it is taken as it is.
double tuneObjective(const TuneScores& s, const TuneScores& base, const TuneWeights& w) {
  double sum = 0.0;
  double weight = 0.0;
  const double scale = s.darkening && base.darkening && *s.darkening > 0.0 && *base.darkening > 0.0
                           ? *base.darkening / *s.darkening
                           : 1.0;
  auto add = [&](const std::optional<double>& v, const std::optional<double>& b, double wt, double k) {
    if (v && b && *b > 0.0 && wt > 0.0) {
      sum += wt * k * *v / *b;
      weight += wt;
    }
  };
  add(s.error, base.error, w.error, 1.0);
  add(s.flicker, base.flicker, w.flicker, scale);
  add(s.ghosting, base.ghosting, w.ghosting, scale);
  return weight > 0.0 ? sum / weight : 1.0;
}

std::vector<std::string> tuneParameters(const Settings& base) {
  std::vector<std::string> p = {"lowVelocitySimilarity", "highVelocitySimilarity",     "velocityScalar",
                                "movingSamplesScalar",   "movingSamplesMinSimilarity", "samplesSmoothing",
                                "depthMinSimilarity"};
  p.push_back(slicedEstimator(base.estimator) ? "gtaoPower" : "intensity");
  if (base.estimator == Estimator::Bitmask) {
    p.push_back("bitmaskThickness");
  }
  return p;
}

Status checkTuneOptions(const TuneOptions& o) {
  if (o.train.empty()) {
    return Status::error(ErrorCode::InvalidArgument, "--train: at least one training scene is needed");
  }
  if (o.rounds < 1 || o.rounds > 8) {
    return Status::error(ErrorCode::InvalidArgument, fmt::format("--rounds {}: must be in [1, 8]", o.rounds));
  }
  if (o.frames < 2 || o.frames > 10000) {
    return Status::error(ErrorCode::InvalidArgument,
                         fmt::format("--frames {}: must be in [2, 10000] (flicker needs two frames)", o.frames));
  }
  if (o.truthEvery < 1 || o.truthEvery > 10000) {
    return Status::error(
        ErrorCode::InvalidArgument,
        fmt::format("--truth-every {}: must be in [1, 10000] (the error is against the truth)", o.truthEvery));
  }
  for (const auto& [name, w] : {std::pair{"error", o.weights.error}, std::pair{"flicker", o.weights.flicker},
                                std::pair{"ghosting", o.weights.ghosting}}) {
    if (!std::isfinite(w) || w < 0.0 || w > 100.0) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--weights: {} weight {} must be in [0, 100]", name, w));
    }
  }
  if (o.weights.error + o.weights.flicker + o.weights.ghosting <= 0.0) {
    return Status::error(ErrorCode::InvalidArgument, "--weights: at least one weight must be positive");
  }
  for (const std::string& p : o.params.empty() ? tuneParameters(o.base.settings) : o.params) {
    if (ruleOf(p) == nullptr) {
      std::vector<std::string> known;
      for (const ParamRule& r : kRules) {
        known.emplace_back(r.name);
      }
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("--params: '{}' cannot be tuned (tunable: {})", p, fmt::join(known, ", ")));
    }
  }
  if (Status st = o.base.settings.validate(); !st) {
    return st.within(fmt::format("base configuration '{}'", o.base.name));
  }
  RunOptions r;
  r.width = o.width;
  r.height = o.height;
  r.frames = o.frames;
  r.out = o.out;
  return checkRunOptions(r);
}

namespace {

// Every scene opened first, so a bad one fails before any work.
Status openTuneScenes(const TuneOptions& o, std::vector<std::unique_ptr<FrameSource>>& sources,
                      std::vector<std::string>& labels) {
  std::vector<SourceSpec> all = o.train;
  all.insert(all.end(), o.heldOut.begin(), o.heldOut.end());
  for (const SourceSpec& spec : all) {
    std::unique_ptr<FrameSource> s;
    if (Status st = openFrameSource(spec, s); !st) {
      return st;
    }
    if (!s->hasScene()) {
      return Status::error(ErrorCode::InvalidArgument,
                           fmt::format("{}: tuning needs scenes with a ray-traced truth (not captures)", s->name()));
    }
    sources.push_back(std::move(s));
    labels.push_back(sceneLabel(spec));
  }
  return {};
}

// The mean objective over scenes [from, to) of `scores` against the base's scores.
double meanObjective(const std::vector<TuneScores>& scores, const std::vector<TuneScores>& base,
                     const TuneWeights& weights, std::size_t from, std::size_t to) {
  double sum = 0.0;
  for (std::size_t i = from; i < to; ++i) {
    sum += tuneObjective(scores[i], base[i], weights);
  }
  return to > from ? sum / static_cast<double>(to - from) : 1.0;
}

// Where the coordinate search ends: the settings, their training scores and objective, and
// every step (one per parameter and round) with the values it tried.
struct SearchResult {
  Settings current;
  std::vector<TuneScores> scores;
  double objective = 1.0;
  nlohmann::json steps = nlohmann::json::array();
};

// Coordinate descent on the training scenes (the first trainCount): each round tries every
// parameter's candidates around the current value and keeps the best one that wins by more than
// rounding.
Status coordinateSearch(const TuneOptions& o, Evaluator& eval, const std::vector<TuneScores>& base,
                        std::size_t trainCount, const std::function<void(const std::string&)>& log, SearchResult& out) {
  Settings& current = out.current;
  std::vector<TuneScores>& currentScores = out.scores;
  double& currentObjective = out.objective;
  nlohmann::json& steps = out.steps;
  current = o.base.settings;
  currentScores.assign(base.begin(), base.begin() + static_cast<std::ptrdiff_t>(trainCount));
  const std::vector<std::string> params = o.params.empty() ? tuneParameters(o.base.settings) : o.params;
  for (int round = 0; round < o.rounds; ++round) {
    for (const std::string& name : params) {
      const ParamRule& rule = *ruleOf(name);
      const std::vector<Settings> candidates = candidatesOf(current, rule, round);
      if (candidates.empty()) {
        continue;
      }
      // Each candidate's scores on every training scene, one run per scene.
      std::vector<std::vector<TuneScores>> perCandidate(candidates.size(), std::vector<TuneScores>(trainCount));
      for (std::size_t i = 0; i < trainCount; ++i) {
        std::vector<TuneScores> s;
        if (Status st = eval.run(i, candidates, s); !st) {
          return st;
        }
        for (std::size_t c = 0; c < candidates.size(); ++c) {
          perCandidate[c][i] = s[c];
        }
      }
      nlohmann::json tried = nlohmann::json::array();
      std::size_t best = candidates.size();
      double bestObjective = currentObjective;
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        const double obj = meanObjective(perCandidate[c], base, o.weights, 0, trainCount);
        tried.push_back({{"value", valueOf(candidates[c], name)}, {"objective", obj}});
        // A candidate must win by more than rounding to move the search.
        if (obj < bestObjective - 1e-4) {
          bestObjective = obj;
          best = c;
        }
      }
      const double from = valueOf(current, name);
      if (best < candidates.size()) {
        current = candidates[best];
        currentScores = perCandidate[best];
        currentObjective = bestObjective;
      }
      steps.push_back({{"round", round + 1},
                       {"param", name},
                       {"from", from},
                       {"to", valueOf(current, name)},
                       {"objective", currentObjective},
                       {"tried", tried}});
      log(fmt::format("tune: round {}, {}: {:.4g} -> {:.4g} (training objective {:.4f})", round + 1, name, from,
                      valueOf(current, name), currentObjective));
    }
  }
  return {};
}

}  // namespace

Status runTune(const TuneOptions& o, nlohmann::json& result) {
  if (Status st = checkTuneOptions(o); !st) {
    return st;
  }
  auto log = [&o](const std::string& line) {
    if (o.log) {
      o.log(line);
    }
  };
  std::vector<std::unique_ptr<FrameSource>> sources;
  std::vector<std::string> labels;
  if (Status st = openTuneScenes(o, sources, labels); !st) {
    return st;
  }
  const std::size_t trainCount = o.train.size();
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) {
    return Status::error(ErrorCode::Io, fmt::format("output folder {}: {}", o.out.string(), ec.message()));
  }
  Evaluator eval(o, sources, labels);
  const bool gtao = slicedEstimator(o.base.settings.estimator);

  // The base on every scene (training and held out): what the ratios divide by.
  std::vector<TuneScores> base(sources.size());
  for (std::size_t i = 0; i < sources.size(); ++i) {
    std::vector<TuneScores> s;
    if (Status st = eval.run(i, {o.base.settings}, s); !st) {
      return st;
    }
    base[i] = s.front();
  }
  SearchResult search;
  if (Status st = coordinateSearch(o, eval, base, trainCount, log, search); !st) {
    return st;
  }
  const Settings& current = search.current;
  const double currentObjective = search.objective;
  const std::vector<TuneScores>& currentScores = search.scores;
  const nlohmann::json& steps = search.steps;

  // The tuned settings on the held-out scenes, and both tables.
  std::vector<TuneScores> tuned(sources.size());
  for (std::size_t i = 0; i < trainCount; ++i) {
    tuned[i] = currentScores[i];
  }
  for (std::size_t i = trainCount; i < sources.size(); ++i) {
    std::vector<TuneScores> s;
    if (Status st = eval.run(i, {current}, s); !st) {
      return st;
    }
    tuned[i] = s.front();
  }
  nlohmann::json tables = {{"train", nlohmann::json::array()}, {"held_out", nlohmann::json::array()}};
  for (std::size_t i = 0; i < sources.size(); ++i) {
    tables[i < trainCount ? "train" : "held_out"].push_back(
        {{"scene", labels[i]},
         {"base", scoresJson(base[i])},
         {"tuned", scoresJson(tuned[i])},
         {"objective", tuneObjective(tuned[i], base[i], o.weights)}});
  }
  const double heldOut = meanObjective(tuned, base, o.weights, trainCount, sources.size());
  result = {
      {"base", o.base.name},
      {"base_settings", settingsJson(o.base.settings)},
      {"tuned_settings", settingsJson(current)},
      {"changed", changedSettings(o.base.settings, current)},
      {"error_metric", gtao ? "rmse_raytraced_visibility" : "rmse_raytraced"},
      {"weights", {{"error", o.weights.error}, {"flicker", o.weights.flicker}, {"ghosting", o.weights.ghosting}}},
      {"size", fmt::format("{}x{}", o.width, o.height)},
      {"frames", o.frames},
      {"truth_every", o.truthEvery},
      {"rounds", o.rounds},
      {"steps", steps},
      {"tables", tables},
      {"objective",
       {{"train", currentObjective},
        {"held_out", sources.size() > trainCount ? nlohmann::json(heldOut) : nlohmann::json(nullptr)}}},
      {"held_out_improved", sources.size() > trainCount ? nlohmann::json(heldOut < 1.0) : nlohmann::json(nullptr)}};
  if (Status st = writeFileText(o.out / "tune.json", result.dump(2) + "\n"); !st) {
    return st;
  }
  return writeFileText(o.out / "tune.md", markdownOf(result));
}

}  // namespace tsao::harness
