#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "mmh/common/error.hpp"

namespace mmh {

/// Strict reader of one YAML file. Every access names the key path; a missing key, a wrong type, an
/// out-of-range value or (at finish()) a key nobody read raises InputError with
/// "FILE:LINE: key.path: problem".
class ConfigNode {
 public:
  /// Parses a file. Throws InputError when it is missing, unreadable or not valid YAML.
  static ConfigNode loadFile(const std::string& path);
  /// Parses text (tests); `name` stands for the file name in messages.
  static ConfigNode loadString(const std::string& text, const std::string& name);

  bool has(const std::string& key) const;
  /// The keys of this map, in file order (reading them is still up to the caller).
  std::vector<std::string> keys() const;
  ConfigNode child(const std::string& key) const;
  std::vector<ConfigNode> list(const std::string& key) const;

  double number(const std::string& key, double lo, double hi) const;
  double numberOr(const std::string& key, double fallback, double lo, double hi) const;
  int integer(const std::string& key, int lo, int hi) const;
  int integerOr(const std::string& key, int fallback, int lo, int hi) const;
  bool boolean(const std::string& key) const;
  bool booleanOr(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string stringOr(const std::string& key, const std::string& fallback) const;
  std::string choice(const std::string& key, const std::vector<std::string>& options) const;
  std::string choiceOr(const std::string& key, const std::string& fallback,
                       const std::vector<std::string>& options) const;
  /// A sequence of exactly `size` numbers (size < 0: any length), each in [lo, hi].
  std::vector<double> numbers(const std::string& key, int size, double lo, double hi) const;
  /// `{xyz: [x, y, z], rpy_deg: [roll, pitch, yaw]}`: a pose in metres and degrees (fixed-axis
  /// roll-pitch-yaw, R = Rz(yaw) Ry(pitch) Rx(roll)).
  Eigen::Isometry3d pose(const std::string& key) const;
  Eigen::Isometry3d poseOr(const std::string& key, const Eigen::Isometry3d& fallback) const;

  /// A path given in this file, resolved against the file's folder.
  std::string pathOf(const std::string& key) const;
  std::string pathOr(const std::string& key, const std::string& fallback) const;

  /// Raises InputError for the first key, in this node or any node reached from it, that no
  /// accessor read. Call once after the whole file is read.
  void finish() const;

  /// An InputError that names this node's file, line and key path.
  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;

  const std::string& file() const;
  std::string keyPath(const std::string& key) const;

 private:
  struct Context;
  ConfigNode(const YAML::Node& node, std::shared_ptr<Context> ctx, std::string path);
  YAML::Node required(const std::string& key) const;
  void markRead(const std::string& key) const;
  int line(const YAML::Node& node) const;

  YAML::Node node_;
  std::shared_ptr<Context> ctx_;
  std::string path_;  // key path of this node, e.g. "base.wheels"
};

}  // namespace mmh
