#include "harness/formats/shot.h"

#include <cmath>
#include <set>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "harness/io/file_bytes.h"
#include "harness/io/json_reader.h"

namespace tsao::harness {
namespace {

using nlohmann::json;

// Larger shot files are refused before reading: a shot is a few kilobytes.
constexpr std::uintmax_t kMaxShotBytes = 16u << 20;

void readPath(const json& j, const std::string& where, bool forProp, Status& st, ShotPath& p) {
  ObjectReader r(j, where, st);
  const std::optional<std::string> type = r.string("type");
  r.require("type");
  if (!r.ok()) {
    return;
  }
  if (*type == "line") {
    r.require("from");
    r.require("to");
    p.kind = ShotPath::Kind::Line;
    p.from = r.vec3("from").value_or(p.from);
    p.to = r.vec3("to").value_or(p.to);
    p.speed = static_cast<float>(r.number("speed", 0.0, 1000.0, true).value_or(1.0));
    r.finish({"type", "from", "to", "speed"});
  } else if (*type == "circle") {
    r.require("center");
    if (forProp) {
      r.require("radius");
    }
    p.kind = ShotPath::Kind::Circle;
    p.center = r.vec3("center").value_or(p.center);
    p.radius = static_cast<float>(r.number("radius", 0.0, 1e6).value_or(0.0));
    p.degreesPerSecond = static_cast<float>(r.number("degrees_per_second", -3600.0, 3600.0).value_or(30.0));
    p.startDegrees = static_cast<float>(r.number("start_degrees", -36000.0, 36000.0).value_or(0.0));
    r.finish({"type", "center", "radius", "degrees_per_second", "start_degrees"});
  } else if (*type == "keys") {
    r.require("keys");
    p.kind = ShotPath::Kind::Keys;
    const json* keys = r.raw("keys");
    r.finish({"type", "keys"});
    if (!r.ok()) {
      return;
    }
    if (!keys->is_array() || keys->empty()) {
      r.fail(r.where("keys"), "expected a non-empty array of {\"frame\", \"position\"}");
      return;
    }
    for (std::size_t i = 0; i < keys->size() && st; ++i) {
      ObjectReader k((*keys)[i], fmt::format("{}.keys[{}]", where, i), st);
      k.require("frame");
      k.require("position");
      const int frame = static_cast<int>(k.integer("frame", 0, 1000000).value_or(0));
      const glm::vec3 pos = k.vec3("position").value_or(glm::vec3(0.0f));
      k.finish({"frame", "position"});
      if (st && !p.keys.empty() && frame <= p.keys.back().first) {
        k.fail(fmt::format("{}.keys[{}].frame", where, i), "key frames must increase");
      }
      p.keys.emplace_back(frame, pos);
    }
  } else {
    r.fail(r.where("type"), fmt::format("'{}' is not a path type (known: line, circle, keys)", *type));
  }
}

void readCamera(const json& j, Status& st, Shot& shot) {
  ObjectReader r(j, "camera", st);
  const int kinds = (r.has("keys") ? 1 : 0) + (r.has("orbit") ? 1 : 0) + (r.has("file_camera") ? 1 : 0);
  if (st && kinds != 1) {
    r.fail("camera", "give exactly one of 'keys', 'orbit' and 'file_camera'");
    return;
  }
  if (const json* keys = r.raw("keys"); keys != nullptr) {
    if (!keys->is_array() || keys->empty()) {
      r.fail("camera.keys", "expected a non-empty array of camera keys");
      return;
    }
    std::vector<ShotCameraKey> out;
    for (std::size_t i = 0; i < keys->size() && st; ++i) {
      const std::string where = fmt::format("camera.keys[{}]", i);
      ObjectReader k((*keys)[i], where, st);
      k.require("frame");
      k.require("eye");
      k.require("target");
      ShotCameraKey key;
      key.frame = static_cast<int>(k.integer("frame", 0, 1000000).value_or(0));
      key.eye = k.vec3("eye").value_or(key.eye);
      key.target = k.vec3("target").value_or(key.target);
      key.fovDegrees = static_cast<float>(k.number("fov", 1.0, 170.0).value_or(60.0));
      key.cut = k.boolean("cut").value_or(false);
      k.finish({"frame", "eye", "target", "fov", "cut"});
      if (st && glm::length(key.target - key.eye) < 1e-4f) {
        k.fail(where, "eye and target are the same point: no view direction");
      }
      if (st && !out.empty() && key.frame <= out.back().frame) {
        k.fail(where + ".frame", "key frames must increase");
      }
      out.push_back(key);
    }
    shot.camera = std::move(out);
  } else if (const json* orbit = r.raw("orbit"); orbit != nullptr) {
    ObjectReader o(*orbit, "camera.orbit", st);
    o.require("center");
    o.require("radius");
    ShotOrbit orb;
    orb.center = o.vec3("center").value_or(orb.center);
    orb.radius = static_cast<float>(o.number("radius", 0.0, 1e6, true).value_or(orb.radius));
    orb.height = static_cast<float>(o.number("height", -kMaxCoordinate, kMaxCoordinate).value_or(orb.center.y + 1.6));
    orb.degreesPerSecond = static_cast<float>(o.number("degrees_per_second", -3600.0, 3600.0).value_or(15.0));
    orb.startDegrees = static_cast<float>(o.number("start_degrees", -36000.0, 36000.0).value_or(0.0));
    orb.fovDegrees = static_cast<float>(o.number("fov", 1.0, 170.0).value_or(60.0));
    o.finish({"center", "radius", "height", "degrees_per_second", "start_degrees", "fov"});
    shot.camera = orb;
  } else if (const json* file = r.raw("file_camera"); file != nullptr) {
    if (file->is_number_integer() && file->get<long long>() >= 0 && file->get<long long>() < 1000000) {
      shot.camera = std::to_string(file->get<long long>());
    } else if (file->is_string() && !file->get<std::string>().empty()) {
      shot.camera = file->get<std::string>();
    } else {
      r.fail("camera.file_camera",
             fmt::format("expected a camera index or a camera node's name, got {}", file->dump()));
    }
  }
  r.finish({"keys", "orbit", "file_camera"});
}

void readProps(const json& j, Status& st, Shot& shot) {
  if (!j.is_array()) {
    st = Status::error(ErrorCode::MalformedData,
                       fmt::format("props: expected an array of props, got {}", jsonTypeName(j)));
    return;
  }
  for (std::size_t i = 0; i < j.size() && st; ++i) {
    const std::string where = fmt::format("props[{}]", i);
    ObjectReader r(j[i], where, st);
    r.require("shape");
    r.require("size");
    r.require("path");
    ShotProp prop;
    prop.name = r.string("name").value_or(fmt::format("prop {}", i));
    const std::string shape = r.string("shape").value_or("sphere");
    if (st && shape != "sphere" && shape != "box") {
      r.fail(where + ".shape", fmt::format("'{}' is not a shape (known: sphere, box)", shape));
    }
    prop.sphere = shape == "sphere";
    if (const json* size = r.raw("size"); size != nullptr && st) {
      if (size->is_number()) {
        const double s = size->get<double>();
        if (!std::isfinite(s) || s <= 0.0 || s > 1000.0) {
          r.fail(where + ".size", fmt::format("{} is out of range (0, 1000]", size->dump()));
        }
        prop.size = glm::vec3(static_cast<float>(s));
      } else if (!prop.sphere) {
        const glm::vec3 s = jsonVec3(*size, where + ".size", st).value_or(glm::vec3(1.0f));
        if (st && (s.x <= 0.0f || s.y <= 0.0f || s.z <= 0.0f || glm::length(s) > 1000.0f)) {
          r.fail(where + ".size", "every side of a box must be positive (and under 1000 m)");
        }
        prop.size = s;
      } else {
        r.fail(where + ".size", fmt::format("a sphere's size is its radius (a number), got {}", size->dump()));
      }
    }
    prop.roll = r.boolean("roll").value_or(prop.sphere);
    if (const json* path = r.raw("path"); path != nullptr && st) {
      readPath(*path, where + ".path", true, st, prop.path);
    }
    r.finish({"name", "shape", "size", "roll", "path"});
    shot.props.push_back(prop);
  }
}

void readMovers(const json& j, Status& st, Shot& shot) {
  if (!j.is_array()) {
    st = Status::error(ErrorCode::MalformedData, fmt::format("movers: expected an array, got {}", jsonTypeName(j)));
    return;
  }
  for (std::size_t i = 0; i < j.size() && st; ++i) {
    const std::string where = fmt::format("movers[{}]", i);
    ObjectReader r(j[i], where, st);
    r.require("node");
    r.require("path");
    ShotMover mover;
    if (const json* node = r.raw("node"); node != nullptr && st) {
      if (node->is_number_integer() && node->get<long long>() >= 0 && node->get<long long>() < 100000000) {
        mover.node = std::to_string(node->get<long long>());
      } else if (node->is_string() && !node->get<std::string>().empty()) {
        mover.node = node->get<std::string>();
      } else {
        r.fail(where + ".node", fmt::format("expected a node index or name, got {}", node->dump()));
      }
    }
    if (const json* path = r.raw("path"); path != nullptr && st) {
      readPath(*path, where + ".path", false, st, mover.path);
    }
    r.finish({"node", "path"});
    shot.movers.push_back(mover);
  }
}

}  // namespace

glm::mat4 ShotPath::transform(double seconds, double fps, float rollRadius) const {
  const glm::vec3 up(0.0f, 1.0f, 0.0f);
  switch (kind) {
    case Kind::Line: {
      const glm::vec3 d = to - from;
      const float length = glm::length(d);
      if (length <= 0.0f) {
        return glm::translate(glm::mat4(1.0f), from);
      }
      const double period = 2.0 * length;
      double s = std::fmod(static_cast<double>(speed) * seconds, period);
      s = s < 0.0 ? s + period : s;
      const auto along = static_cast<float>(s <= length ? s : period - s);
      const glm::vec3 dir = d / length;
      glm::mat4 m = glm::translate(glm::mat4(1.0f), from + dir * along);
      const glm::vec3 axis = glm::cross(up, dir);
      if (rollRadius > 0.0f && glm::length(axis) > 1e-3f) {
        // Rolling without slipping: the turn is the distance along the line over the radius.
        m = glm::rotate(m, along / rollRadius, glm::normalize(axis));
      }
      return m;
    }
    case Kind::Circle: {
      const auto theta =
          static_cast<float>(glm::radians(static_cast<double>(startDegrees) + degreesPerSecond * seconds));
      const glm::vec3 at = center + radius * glm::vec3(std::cos(theta), 0.0f, std::sin(theta));
      return glm::rotate(glm::translate(glm::mat4(1.0f), at), -theta, up);
    }
    case Kind::Keys: {
      const double frame = seconds * fps;
      glm::vec3 at = keys.front().second;
      for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
        if (frame >= keys[i].first && frame < keys[i + 1].first) {
          const double s = (frame - keys[i].first) / static_cast<double>(keys[i + 1].first - keys[i].first);
          at = glm::mix(keys[i].second, keys[i + 1].second, static_cast<float>(s));
          break;
        }
        at = keys[i + 1].second;
      }
      if (frame < keys.front().first) {
        at = keys.front().second;
      }
      return glm::translate(glm::mat4(1.0f), at);
    }
  }
  return glm::mat4(1.0f);
}

Status parseShot(std::string_view text, const std::string& name, Shot& out) {
  out = Shot();
  out.name = name;
  json j;
  if (Status st = parseJsonText(text, name, j); !st) {
    return st;
  }
  Status st;
  ObjectReader r(j, "", st);
  if (auto v = r.integer("frames", 1, 100000)) {
    out.frames = static_cast<int>(*v);
  }
  out.fps = r.number("fps", 0.0, 1000.0, true);
  if (auto v = r.number("scale", 0.0, 1e6, true)) {
    out.scale = static_cast<float>(*v);
  }
  if (auto v = r.number("radius", 0.0, 100.0, true)) {
    out.radius = static_cast<float>(*v);
  }
  if (auto v = r.number("near", 0.0, 1e4, true)) {
    out.nearPlane = static_cast<float>(*v);
  }
  if (auto v = r.number("far", 0.0, 1e7, true)) {
    out.farPlane = static_cast<float>(*v);
  }
  if (st && out.nearPlane && out.farPlane && *out.farPlane <= *out.nearPlane) {
    r.fail("far", fmt::format("{} is not beyond near ({})", *out.farPlane, *out.nearPlane));
  }
  out.animations = r.boolean("animations").value_or(true);
  (void)r.string("comment");
  if (const json* camera = r.raw("camera"); camera != nullptr && st) {
    readCamera(*camera, st, out);
  }
  if (const json* cuts = r.raw("cuts"); cuts != nullptr && st) {
    if (!cuts->is_array()) {
      r.fail("cuts", fmt::format("expected an array of frame numbers, got {}", jsonTypeName(*cuts)));
    }
    for (std::size_t i = 0; st && i < cuts->size(); ++i) {
      const json& c = (*cuts)[i];
      if (!c.is_number_integer() || c.get<long long>() < 1 || c.get<long long>() > 1000000) {
        r.fail(fmt::format("cuts[{}]", i), fmt::format("{} is not a frame number in [1, 1000000]", c.dump()));
      } else {
        out.cuts.push_back(static_cast<int>(c.get<long long>()));
      }
    }
  }
  if (const json* props = r.raw("props"); props != nullptr && st) {
    out.propsGiven = true;
    readProps(*props, st, out);
  }
  if (const json* movers = r.raw("movers"); movers != nullptr && st) {
    readMovers(*movers, st, out);
  }
  r.finish({"comment", "frames", "fps", "scale", "radius", "near", "far", "camera", "cuts", "animations", "movers",
            "props"});
  if (st && out.frames) {
    for (int c : out.cuts) {
      if (c >= *out.frames) {
        st = Status::error(ErrorCode::MalformedData,
                           fmt::format("cuts: frame {} is not within the shot's {} frames", c, *out.frames));
        break;
      }
    }
  }
  if (!st) {
    return st.within(name);
  }
  return {};
}

Status loadShot(const std::filesystem::path& file, Shot& out) {
  std::string text;
  if (Status st = readFileText(file, kMaxShotBytes, text); !st) {
    return st;
  }
  return parseShot(text, file.string(), out);
}

}  // namespace tsao::harness
