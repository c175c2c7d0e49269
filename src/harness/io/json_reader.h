// Strict reading of JSON input files (shots, capture manifests and cameras): each key is taken
// once by a typed getter that checks type and range, and finish() fails on any key nobody took,
// so a typo is an error that names the key's path, not a silently ignored setting.
#ifndef TSAO_HARNESS_JSON_READER_H
#define TSAO_HARNESS_JSON_READER_H

#include <initializer_list>
#include <optional>
#include <set>
#include <string>

#include <glm/mat4x4.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <nlohmann/json.hpp>

#include "tsao/tsao.h"

namespace tsao::harness {

// Coordinates beyond this (metres) are refused: float positions lose the precision AO needs.
constexpr float kMaxCoordinate = 1e7f;

// "a number", "a string", ...: for messages.
std::string jsonTypeName(const nlohmann::json& j);

// Parses JSON text; the message names `name` and where the syntax broke.
Status parseJsonText(std::string_view text, const std::string& name, nlohmann::json& out);

// [x, y, z]: three finite numbers within kMaxCoordinate.
std::optional<glm::vec3> jsonVec3(const nlohmann::json& v, const std::string& where, Status& st);

// Reads one JSON object strictly. The first error is kept in `status`; later calls do nothing.
class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& j, std::string path, Status& status);

  bool has(const char* key) const;
  std::string where(const char* key) const;

  // A number in [lo, hi] (open at either end when the flag says so).
  std::optional<double> number(const char* key, double lo, double hi, bool openLo = false, bool openHi = false);
  std::optional<long long> integer(const char* key, long long lo, long long hi);
  std::optional<bool> boolean(const char* key);
  std::optional<std::string> string(const char* key);
  // A string that must be one of `choices`.
  std::optional<std::string> choice(const char* key, std::initializer_list<const char*> choices);
  std::optional<glm::vec3> vec3(const char* key);
  std::optional<glm::vec2> vec2(const char* key, double limit);
  // 16 finite numbers, in the order listed (the caller says what the order means).
  std::optional<glm::mat4> mat4(const char* key);
  // A value of any type, for the caller to read (objects and arrays).
  const nlohmann::json* raw(const char* key);
  // Fails when the key is absent.
  void require(const char* key);
  void fail(const std::string& where, const std::string& what);
  bool ok() const { return status_.ok(); }
  // Fails on keys that no getter took, listing the known ones.
  void finish(std::initializer_list<const char*> known);

 private:
  const nlohmann::json* take(const char* key);
  const nlohmann::json& j_;
  std::string path_;
  Status& status_;
  std::set<std::string> taken_;
};

}  // namespace tsao::harness

#endif
