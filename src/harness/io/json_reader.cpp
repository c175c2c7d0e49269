#include "harness/io/json_reader.h"

#include <climits>
#include <cmath>
#include <vector>

#include <fmt/format.h>

namespace tsao::harness {

using nlohmann::json;

std::string jsonTypeName(const json& j) {
  switch (j.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "a number";
  }
}

Status parseJsonText(std::string_view text, const std::string& name, json& out) {
  try {
    out = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers like 1e999
    const std::string what = e.what();
    const auto at = what.find("parse error");
    return Status::error(ErrorCode::MalformedData,
                         fmt::format("{}: not valid JSON: {}", name, at == std::string::npos ? what : what.substr(at)));
  }
  return {};
}

std::optional<glm::vec3> jsonVec3(const json& v, const std::string& where, Status& st) {
  if (!st) {
    return std::nullopt;
  }
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number()) {
    st = Status::error(ErrorCode::MalformedData,
                       fmt::format("{}: expected [x, y, z] (three numbers), got {}", where, v.dump()));
    return std::nullopt;
  }
  glm::vec3 out;
  for (int i = 0; i < 3; ++i) {
    const double x = v[static_cast<std::size_t>(i)].get<double>();
    if (!std::isfinite(x) || std::abs(x) > kMaxCoordinate) {
      st = Status::error(ErrorCode::MalformedData, fmt::format("{}: {} is not a usable coordinate", where, v.dump()));
      return std::nullopt;
    }
    out[i] = static_cast<float>(x);
  }
  return out;
}

ObjectReader::ObjectReader(const json& j, std::string path, Status& status)
    : j_(j), path_(std::move(path)), status_(status) {
  if (status_ && !j_.is_object()) {
    fail(path_.empty() ? "the file" : path_, fmt::format("expected an object, got {}", jsonTypeName(j_)));
  }
}

bool ObjectReader::has(const char* key) const { return status_ && j_.is_object() && j_.contains(key); }

std::string ObjectReader::where(const char* key) const { return path_.empty() ? key : path_ + "." + key; }

std::optional<double> ObjectReader::number(const char* key, double lo, double hi, bool openLo, bool openHi) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_number()) {
    fail(where(key), fmt::format("expected a number, got {}", jsonTypeName(*v)));
    return std::nullopt;
  }
  const double x = v->get<double>();
  if (!std::isfinite(x) || (openLo ? x <= lo : x < lo) || (openHi ? x >= hi : x > hi)) {
    fail(where(key),
         fmt::format("{} is out of range {}{}, {}{}", v->dump(), openLo ? "(" : "[", lo, hi, openHi ? ")" : "]"));
    return std::nullopt;
  }
  return x;
}

std::optional<long long> ObjectReader::integer(const char* key, long long lo, long long hi) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_number_integer()) {
    fail(where(key), fmt::format("expected a whole number, got {}", v->is_number() ? v->dump() : jsonTypeName(*v)));
    return std::nullopt;
  }
  if (v->is_number_unsigned() && v->get<unsigned long long>() > static_cast<unsigned long long>(LLONG_MAX)) {
    fail(where(key), fmt::format("{} is out of range [{}, {}]", v->dump(), lo, hi));
    return std::nullopt;
  }
  const long long x = v->get<long long>();
  if (x < lo || x > hi) {
    fail(where(key), fmt::format("{} is out of range [{}, {}]", x, lo, hi));
    return std::nullopt;
  }
  return x;
}

std::optional<bool> ObjectReader::boolean(const char* key) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_boolean()) {
    fail(where(key), fmt::format("expected true or false, got {}", jsonTypeName(*v)));
    return std::nullopt;
  }
  return v->get<bool>();
}

std::optional<std::string> ObjectReader::string(const char* key) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_string()) {
    fail(where(key), fmt::format("expected a string, got {}", jsonTypeName(*v)));
    return std::nullopt;
  }
  return v->get<std::string>();
}

std::optional<std::string> ObjectReader::choice(const char* key, std::initializer_list<const char*> choices) {
  std::optional<std::string> s = string(key);
  if (!s) {
    return s;
  }
  for (const char* c : choices) {
    if (*s == c) {
      return s;
    }
  }
  std::vector<std::string> names(choices.begin(), choices.end());
  fail(where(key), fmt::format("'{}' is not one of {}", *s, fmt::join(names, ", ")));
  return std::nullopt;
}

std::optional<glm::vec3> ObjectReader::vec3(const char* key) {
  const json* v = take(key);
  return v == nullptr ? std::nullopt : jsonVec3(*v, where(key), status_);
}

std::optional<glm::vec2> ObjectReader::vec2(const char* key, double limit) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_array() || v->size() != 2 || !(*v)[0].is_number() || !(*v)[1].is_number()) {
    fail(where(key), fmt::format("expected [x, y] (two numbers), got {}", v->dump()));
    return std::nullopt;
  }
  const double x = (*v)[0].get<double>();
  const double y = (*v)[1].get<double>();
  if (!std::isfinite(x) || !std::isfinite(y) || std::abs(x) > limit || std::abs(y) > limit) {
    fail(where(key), fmt::format("{} is out of range [-{}, {}]", v->dump(), limit, limit));
    return std::nullopt;
  }
  return glm::vec2(static_cast<float>(x), static_cast<float>(y));
}

std::optional<glm::mat4> ObjectReader::mat4(const char* key) {
  const json* v = take(key);
  if (v == nullptr) {
    return std::nullopt;
  }
  if (!v->is_array() || v->size() != 16) {
    fail(where(key), fmt::format("expected 16 numbers, got {}",
                                 v->is_array() ? fmt::format("{} values", v->size()) : jsonTypeName(*v)));
    return std::nullopt;
  }
  glm::mat4 m;
  for (int i = 0; i < 16; ++i) {
    const json& e = (*v)[static_cast<std::size_t>(i)];
    if (!e.is_number() || !std::isfinite(e.get<double>())) {
      fail(where(key), fmt::format("element {} is {}, not a finite number", i, e.dump()));
      return std::nullopt;
    }
    m[i / 4][i % 4] = static_cast<float>(e.get<double>());
  }
  return m;
}

const json* ObjectReader::raw(const char* key) { return take(key); }

void ObjectReader::require(const char* key) {
  if (status_ && j_.is_object() && !j_.contains(key)) {
    fail(where(key), "missing (required)");
  }
}

void ObjectReader::fail(const std::string& where, const std::string& what) {
  if (status_) {
    status_ = Status::error(ErrorCode::MalformedData, fmt::format("{}: {}", where, what));
  }
}

void ObjectReader::finish(std::initializer_list<const char*> known) {
  if (!status_ || !j_.is_object()) {
    return;
  }
  for (const auto& item : j_.items()) {
    if (taken_.count(item.key()) == 0) {
      std::vector<std::string> names(known.begin(), known.end());
      fail(path_.empty() ? item.key() : path_ + "." + item.key(),
           fmt::format("unknown key (known here: {})", fmt::join(names, ", ")));
      return;
    }
  }
}

const json* ObjectReader::take(const char* key) {
  if (!status_ || !j_.is_object()) {
    return nullptr;
  }
  taken_.insert(key);
  const auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

}  // namespace tsao::harness
