#include "mmh/common/config.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "mmh/common/geometry.hpp"

namespace mmh {

struct ConfigNode::Context {
  std::string file;
  // Key paths of every map node handed out, and the keys read from each.
  std::map<std::string, std::set<std::string>> read;
  std::map<std::string, YAML::Node> maps;
};

namespace {
std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}
}  // namespace

ConfigNode ConfigNode::loadFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read file");
  return loadString(ss.str(), path);
}

namespace {

constexpr std::size_t kMaxFileBytes = 4u << 20;
constexpr int kMaxFlowDepth = 64;     ///< [ and { nesting
constexpr int kMaxBlockColumn = 256;  ///< indentation plus "- " prefixes of a line

/// yaml-cpp parses nesting by recursion: a file nested thousands deep overflows the stack. Config
/// files are shallow, so anything deep is refused before it reaches the parser.
void checkNesting(const std::string& text, const std::string& name) {
  if (text.size() > kMaxFileBytes) throw InputError(name + ":1: file larger than 4 MiB");
  int depth = 0, line = 1, column = 0;
  bool line_start = true, in_single = false, in_double = false, in_comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      column = 0;
      line_start = true;
      in_comment = false;
      continue;
    }
    if (line_start) {
      const bool dash = c == '-' && (i + 1 == text.size() || text[i + 1] == ' ');
      if (c == ' ' || dash) {
        if (++column > kMaxBlockColumn) {
          throw InputError(name + ":" + std::to_string(line) + ": nested too deeply");
        }
        continue;
      }
      line_start = false;
    }
    if (in_comment) continue;
    if (in_double) {
      if (c == '\\')
        ++i;
      else if (c == '"')
        in_double = false;
      continue;
    }
    if (in_single) {
      if (c == '\'') in_single = false;
      continue;
    }
    if (c == '#')
      in_comment = true;
    else if (c == '"')
      in_double = true;
    else if (c == '\'')
      in_single = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxFlowDepth) {
        throw InputError(name + ":" + std::to_string(line) + ": nested too deeply");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

}  // namespace

ConfigNode ConfigNode::loadString(const std::string& text, const std::string& name) {
  checkNesting(text, name);
  auto ctx = std::make_shared<Context>();
  ctx->file = name;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(name + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
  }
  if (!root.IsMap()) throw InputError(name + ":1: top level must be a map of keys");
  ctx->maps.emplace("", root);
  return ConfigNode(root, ctx, "");
}

ConfigNode::ConfigNode(const YAML::Node& node, std::shared_ptr<Context> ctx, std::string path)
    : node_(node), ctx_(std::move(ctx)), path_(std::move(path)) {}

const std::string& ConfigNode::file() const { return ctx_->file; }

std::string ConfigNode::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

int ConfigNode::line(const YAML::Node& node) const { return node.Mark().line + 1; }

void ConfigNode::fail(const std::string& key, const std::string& problem) const {
  // yaml-cpp's Node::operator= writes through to the referenced node: never assign nodes here.
  const YAML::Node& self = node_;
  const int ln = (self.IsMap() && self[key]) ? line(self[key]) : line(self);
  throw InputError(ctx_->file + ":" + std::to_string(std::max(1, ln)) + ": " + keyPath(key) + ": " +
                   problem);
}

void ConfigNode::markRead(const std::string& key) const { ctx_->read[path_].insert(key); }

bool ConfigNode::has(const std::string& key) const {
  markRead(key);
  const YAML::Node& self = node_;
  return self.IsMap() && self[key] && !self[key].IsNull();
}

std::vector<std::string> ConfigNode::keys() const {
  std::vector<std::string> out;
  for (auto it = node_.begin(); it != node_.end(); ++it) out.push_back(it->first.as<std::string>());
  return out;
}

YAML::Node ConfigNode::required(const std::string& key) const {
  markRead(key);
  const YAML::Node& self = node_;
  if (!self.IsMap() || !self[key] || self[key].IsNull()) fail(key, "missing required key");
  return self[key];
}

ConfigNode ConfigNode::child(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsMap()) fail(key, "must be a map of keys");
  const std::string p = keyPath(key);
  ctx_->maps.erase(p);
  ctx_->maps.emplace(p, n);
  ctx_->read[p];
  return ConfigNode(n, ctx_, p);
}

std::vector<ConfigNode> ConfigNode::list(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsSequence()) fail(key, "must be a list");
  std::vector<ConfigNode> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string p = keyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) {
      throw InputError(ctx_->file + ":" + std::to_string(line(n[i])) + ": " + p +
                       ": must be a map of keys");
    }
    ctx_->maps.erase(p);
    ctx_->maps.emplace(p, n[i]);
    ctx_->read[p];
    out.push_back(ConfigNode(n[i], ctx_, p));
  }
  return out;
}

double ConfigNode::number(const std::string& key, double lo, double hi) const {
  YAML::Node n = required(key);
  double v = 0.0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not scalar");
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number");
  }
  if (!std::isfinite(v)) fail(key, "must be a finite number");
  if (v < lo || v > hi) {
    fail(key,
         "must be in [" + formatNumber(lo) + ", " + formatNumber(hi) + "], got " + formatNumber(v));
  }
  return v;
}

double ConfigNode::numberOr(const std::string& key, double fallback, double lo, double hi) const {
  return has(key) ? number(key, lo, hi) : fallback;
}

int ConfigNode::integer(const std::string& key, int lo, int hi) const {
  YAML::Node n = required(key);
  long long v = 0;
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not scalar");
    v = n.as<long long>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer");
  }
  if (v < lo || v > hi) {
    fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                  std::to_string(v));
  }
  return static_cast<int>(v);
}

int ConfigNode::integerOr(const std::string& key, int fallback, int lo, int hi) const {
  return has(key) ? integer(key, lo, hi) : fallback;
}

bool ConfigNode::boolean(const std::string& key) const {
  YAML::Node n = required(key);
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "not scalar");
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false");
  }
}

bool ConfigNode::booleanOr(const std::string& key, bool fallback) const {
  return has(key) ? boolean(key) : fallback;
}

std::string ConfigNode::string(const std::string& key) const {
  YAML::Node n = required(key);
  if (!n.IsScalar()) fail(key, "expected a string");
  return n.as<std::string>();
}

std::string ConfigNode::stringOr(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string ConfigNode::choice(const std::string& key,
                               const std::vector<std::string>& options) const {
  std::string v = string(key);
  for (const auto& o : options) {
    if (o == v) return v;
  }
  std::string all;
  for (const auto& o : options) all += (all.empty() ? "" : ", ") + o;
  fail(key, "must be one of {" + all + "}, got '" + v + "'");
}

std::string ConfigNode::choiceOr(const std::string& key, const std::string& fallback,
                                 const std::vector<std::string>& options) const {
  return has(key) ? choice(key, options) : fallback;
}

std::vector<double> ConfigNode::numbers(const std::string& key, int size, double lo,
                                        double hi) const {
  YAML::Node n = required(key);
  if (!n.IsSequence()) fail(key, "expected a list of numbers");
  if (size >= 0 && static_cast<int>(n.size()) != size) {
    fail(key, "expected " + std::to_string(size) + " numbers, got " + std::to_string(n.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double v = 0.0;
    try {
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      fail(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      fail(key, "element " + std::to_string(i) + " must be in [" + formatNumber(lo) + ", " +
                    formatNumber(hi) + "], got " + formatNumber(v));
    }
    out.push_back(v);
  }
  return out;
}

Eigen::Isometry3d ConfigNode::pose(const std::string& key) const {
  const ConfigNode p = child(key);
  const auto xyz = p.numbers("xyz", 3, -1e3, 1e3);
  const auto rpy = p.numbers("rpy_deg", 3, -360.0, 360.0);
  return makePose(Eigen::Vector3d(xyz[0], xyz[1], xyz[2]), deg2rad(rpy[0]), deg2rad(rpy[1]),
                  deg2rad(rpy[2]));
}

Eigen::Isometry3d ConfigNode::poseOr(const std::string& key,
                                     const Eigen::Isometry3d& fallback) const {
  return has(key) ? pose(key) : fallback;
}

namespace {
std::string resolveAgainst(const std::string& file, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(file).parent_path() / p;
  return p.lexically_normal().string();
}
}  // namespace

std::string ConfigNode::pathOf(const std::string& key) const {
  return resolveAgainst(ctx_->file, string(key));
}

std::string ConfigNode::pathOr(const std::string& key, const std::string& fallback) const {
  return resolveAgainst(ctx_->file, has(key) ? string(key) : fallback);
}

void ConfigNode::finish() const {
  const std::string prefix = path_;
  for (const auto& [p, n] : ctx_->maps) {
    const bool below = prefix.empty() || p == prefix || p.rfind(prefix + ".", 0) == 0 ||
                       p.rfind(prefix + "[", 0) == 0;
    if (!below) continue;
    const auto& read = ctx_->read[p];
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.as<std::string>();
      if (read.count(k) == 0) {
        throw InputError(ctx_->file + ":" + std::to_string(it->first.Mark().line + 1) + ": " +
                         (p.empty() ? k : p + "." + k) + ": unknown key");
      }
    }
  }
}

}  // namespace mmh
