#pragma once

#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace mmh::fleet {

using Json = nlohmann::json;

/// The VDA 5050 version mmh speaks (the header's `version`; the topics' `v2`).
inline constexpr const char* kVdaVersion = "2.0.0";

/// The topics of VDA 5050 v2.0 whose messages mmh reads or writes, each with a JSON Schema of its
/// own in config/vda5050/TOPIC.schema.json.
inline const std::vector<std::string>& vdaTopics() {
  static const std::vector<std::string> t = {"order",         "instantActions", "state",
                                             "visualization", "connection",     "factsheet"};
  return t;
}

/// Checks messages against the project's VDA 5050 v2.0 JSON Schemas (valijson over nlohmann-json).
class MessageValidator {
 public:
  /// Reads every topic's schema from `schema_dir`; InputError naming the file when one is missing
  /// or not a schema.
  explicit MessageValidator(const std::string& schema_dir);
  /// "" when `msg` is a valid message of `topic`; else its first violations, as
  /// "nodes[0].released: ..." (a topic without a schema is an error too).
  std::string check(const std::string& topic, const Json& msg) const;

 private:
  struct Impl;
  std::shared_ptr<const Impl> impl_;
};

/// ISO 8601 in UTC with milliseconds: "2026-12-17T23:57:26.123Z".
std::string isoTimestamp(
    std::chrono::system_clock::time_point t = std::chrono::system_clock::now());

/// An entry of the state's `errors`: the spec's error type ("orderError", "orderUpdateError",
/// "noRouteError", "validationError", ...), what it refers to, and why.
struct VdaError {
  std::string type;
  std::vector<std::pair<std::string, std::string>> references;  ///< referenceKey, referenceValue
  std::string description;
  bool fatal = false;  ///< errorLevel FATAL (the robot cannot go on), else WARNING
  Json toJson() const;
};

}  // namespace mmh::fleet
