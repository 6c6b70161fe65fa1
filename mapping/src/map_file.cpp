#include "mmh/mapping/map_file.hpp"

#include <fcntl.h>
#include <octomap/OcTree.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/console/print.h>
#include <pcl/conversions.h>
#include <pcl/io/lzf.h>
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>

#include "mmh/common/config.hpp"
#include "mmh/common/error.hpp"
#include "mmh/common/image_io.hpp"
#include "octree_slice.hpp"

namespace mmh::mapping {

namespace {

/// A map read from a file becomes a grid in memory: more cells than this are refused (a fuzzed
/// file spanning 1e5 x 1e5 cells asked for 10 GB).
constexpr double kMaxSliceCells = 4e7;

std::string readAll(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw InputError(path + ": no such map file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open map file");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

std::string extensionOf(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

/// "# frame_id: NAME" in the header lines of a text header.
std::string frameFromComments(const std::string& header) {
  std::istringstream is(header);
  std::string line;
  while (std::getline(is, line)) {
    const std::size_t k = line.find("frame_id:");
    if (line.rfind('#', 0) == 0 && k != std::string::npos) {
      std::string f = line.substr(k + 9);
      f.erase(0, f.find_first_not_of(" \t"));
      f.erase(f.find_last_not_of(" \t\r") + 1);
      return f;
    }
  }
  return {};
}

/// Walks OctoMap's binary node stream (two bytes per inner node: two bits per child, 01 free
/// leaf, 10 occupied leaf, 11 inner) and returns the number of nodes; throws on a stream that
/// ends early, goes deeper than the tree or has bytes left over.
std::size_t checkBinaryTree(const std::string& path, const std::string& data, std::size_t pos) {
  struct Frame {
    unsigned depth;
  };
  std::vector<Frame> stack{{0}};
  std::size_t nodes = 1;
  while (!stack.empty()) {
    const Frame f = stack.back();
    stack.pop_back();
    if (pos + 2 > data.size()) {
      throw InputError(path + ": truncated OctoMap data (ends inside the node stream at byte " +
                       std::to_string(data.size()) + ")");
    }
    const auto b0 = static_cast<unsigned char>(data[pos]);
    const auto b1 = static_cast<unsigned char>(data[pos + 1]);
    pos += 2;
    // Children with children are read after all eight, in order: push them reversed.
    std::vector<unsigned> inner;
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned byte = i < 4 ? b0 : b1;
      const unsigned k = i % 4;
      const bool lo = (byte >> (2 * k)) & 1u, hi = (byte >> (2 * k + 1)) & 1u;
      if (lo || hi) ++nodes;
      if (lo && hi) inner.push_back(i);
    }
    if (!inner.empty() && f.depth + 1 >= 16) {
      throw InputError(path + ": corrupt OctoMap data (a node deeper than the tree's 16 levels)");
    }
    for (auto it = inner.rbegin(); it != inner.rend(); ++it) stack.push_back({f.depth + 1});
  }
  if (pos != data.size()) {
    throw InputError(path + ": corrupt OctoMap data (" + std::to_string(data.size() - pos) +
                     " bytes after the node stream)");
  }
  return nodes;
}

MapFile readBt(const std::string& path, double z_min, double z_max) {
  const std::string data = readAll(path);
  const std::string magic = "# Octomap OcTree binary file";
  if (data.compare(0, magic.size(), magic) != 0) {
    throw InputError(path + ": not an OctoMap binary file (no '" + magic + "' header)");
  }
  // Header lines up to "data".
  std::size_t pos = 0;
  std::string id, header;
  long long size = -1;
  double res = -1.0;
  bool got_data = false;
  while (pos < data.size() && !got_data) {
    const std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) break;
    const std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    header += line + "\n";
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "id") {
      ls >> id;
    } else if (key == "size") {
      ls >> size;
    } else if (key == "res") {
      ls >> res;
    } else if (key == "data") {
      got_data = true;
    } else {
      throw InputError(path + ": corrupt OctoMap header (unknown line '" + line.substr(0, 40) +
                       "')");
    }
  }
  if (!got_data) throw InputError(path + ": truncated OctoMap header (no 'data' line)");
  if (id != "OcTree") {
    throw InputError(path + ": OctoMap tree type '" + id + "' is not supported (only OcTree)");
  }
  if (!(res > 0.0 && res < 100.0)) throw InputError(path + ": corrupt OctoMap header (res)");
  if (size < 0) throw InputError(path + ": corrupt OctoMap header (size)");
  MapFile m;
  m.path = path;
  m.format = "octomap-bt";
  m.frame_id = frameFromComments(header);
  if (size == 0) {
    if (pos != data.size()) throw InputError(path + ": corrupt OctoMap data (size 0 with data)");
  } else {
    const std::size_t nodes = checkBinaryTree(path, data, pos);
    if (nodes != static_cast<std::size_t>(size)) {
      throw InputError(path + ": corrupt OctoMap data (header says " + std::to_string(size) +
                       " nodes, the stream holds " + std::to_string(nodes) + ")");
    }
  }
  octomap::OcTree tree(res);
  std::istringstream is(data);
  bool ok = false;
  {
    const QuietStderr quiet;  // the structure was checked above: its messages say nothing new
    ok = static_cast<bool>(tree.readBinary(is));
  }
  if (!ok) throw InputError(path + ": OctoMap could not read the file");
  m.tree_nodes = tree.size();
  try {
    m.grid = sliceOfTree(tree, z_min, z_max, kMaxSliceCells);
  } catch (const std::length_error& e) {
    throw InputError(path + ": OctoMap tree too large to slice: " + e.what() +
                     " (more than 40 million)");
  }
  return m;
}

/// Checks a PCD header (up to DATA) for what PCL's reader takes on trust: FIELDS, SIZE, TYPE
/// and COUNT of one length, sizes of 1, 2, 4 or 8 bytes, WIDTH x HEIGHT = POINTS, x and y among
/// the fields, and for binary data all the points' bytes present.
struct PcdLayout {
  std::string kind;  ///< ascii, binary, binary_compressed
  std::vector<std::string> names, types;
  std::vector<long long> sizes, counts;
  long long points = 0, point_bytes = 0;
  std::size_t data_pos = 0;
};

PcdLayout checkPcdHeader(const std::string& path, const std::string& data) {
  std::size_t pos = 0;
  std::map<std::string, std::vector<std::string>> h;
  std::string kind;
  while (pos < data.size() && kind.empty()) {
    std::size_t eol = data.find('\n', pos);
    if (eol == std::string::npos) eol = data.size();
    const std::string line = data.substr(pos, eol - pos);
    pos = eol + 1;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ls(line);
    std::string key, v;
    ls >> key;
    std::vector<std::string> values;
    while (ls >> v) values.push_back(v);
    if (key == "DATA") {
      kind = values.empty() ? "?" : values[0];
    } else if (key == "VERSION" || key == "FIELDS" || key == "SIZE" || key == "TYPE" ||
               key == "COUNT" || key == "WIDTH" || key == "HEIGHT" || key == "VIEWPOINT" ||
               key == "POINTS") {
      if (h.count(key)) {
        throw InputError(path + ": corrupt PCD header (" + key + " twice)");
      }
      h[key] = values;
    } else {
      throw InputError(path + ": corrupt PCD header (unknown line '" + line.substr(0, 32) + "')");
    }
  }
  const auto fail = [&](const std::string& what) {
    throw InputError(path + ": corrupt PCD header (" + what + ")");
  };
  if (!h.count("VERSION") || h["VERSION"].size() != 1 ||
      (h["VERSION"][0] != "0.7" && h["VERSION"][0] != ".7")) {
    fail("VERSION must be 0.7");
  }
  if (h.count("VIEWPOINT") && h["VIEWPOINT"].size() != 7) fail("VIEWPOINT needs 7 numbers");
  if (kind.empty()) fail("no DATA line");
  if (kind != "ascii" && kind != "binary" && kind != "binary_compressed") fail("DATA " + kind);
  for (const char* k : {"FIELDS", "SIZE", "TYPE", "WIDTH", "HEIGHT", "POINTS"}) {
    if (h.find(k) == h.end() || h[k].empty()) fail(std::string("no ") + k);
  }
  const std::size_t n = h["FIELDS"].size();
  if (h["SIZE"].size() != n || h["TYPE"].size() != n ||
      (h.count("COUNT") && h["COUNT"].size() != n)) {
    fail("FIELDS, SIZE, TYPE and COUNT differ in length");
  }
  const auto number = [&](const std::string& t, const char* what) {
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      fail(what);
    }
    return std::stoll(t);
  };
  PcdLayout L;
  L.kind = kind;
  L.names = h["FIELDS"];
  L.types = h["TYPE"];
  L.data_pos = pos;
  long long point_bytes = 0;
  bool x = false, y = false;
  for (std::size_t i = 0; i < n; ++i) {
    const long long size = number(h["SIZE"][i], "SIZE");
    const long long count = h.count("COUNT") ? number(h["COUNT"][i], "COUNT") : 1;
    L.sizes.push_back(size);
    L.counts.push_back(count);
    if (size != 1 && size != 2 && size != 4 && size != 8) fail("SIZE " + h["SIZE"][i]);
    if (h["TYPE"][i] != "I" && h["TYPE"][i] != "U" && h["TYPE"][i] != "F") fail("TYPE");
    if (count < 1 || count > 1000000) fail("COUNT");
    point_bytes += size * count;
    x = x || h["FIELDS"][i] == "x";
    y = y || h["FIELDS"][i] == "y";
  }
  if (!x || !y) throw InputError(path + ": PCD file has no x and y fields");
  const long long w = number(h["WIDTH"][0], "WIDTH"), ht = number(h["HEIGHT"][0], "HEIGHT");
  const long long points = number(h["POINTS"][0], "POINTS");
  if (w * ht != points) fail("WIDTH x HEIGHT is not POINTS");
  const long long left = static_cast<long long>(data.size()) - static_cast<long long>(pos);
  if (kind == "binary" && left < points * point_bytes) {
    throw InputError(path + ": truncated PCD file (" + std::to_string(std::max(0LL, left)) +
                     " of " + std::to_string(points * point_bytes) + " data bytes)");
  }
  if (kind == "binary_compressed") {
    if (left < 8) throw InputError(path + ": truncated PCD file (no compressed sizes)");
    uint32_t compressed = 0, raw = 0;
    std::memcpy(&compressed, data.data() + pos, 4);
    std::memcpy(&raw, data.data() + pos + 4, 4);
    if (static_cast<long long>(compressed) > left - 8 ||
        static_cast<long long>(raw) != points * point_bytes) {
      fail("compressed sizes do not fit the file or the points");
    }
  }
  L.points = points;
  L.point_bytes = point_bytes;
  return L;
}

double valueAt(const char* p, const std::string& type, long long size) {
  if (type == "F") {
    if (size == 4) {
      float f;
      std::memcpy(&f, p, 4);
      return f;
    }
    if (size == 8) {
      double d;
      std::memcpy(&d, p, 8);
      return d;
    }
    return std::numeric_limits<double>::quiet_NaN();
  }
  int64_t v = 0;
  uint64_t u = 0;
  std::memcpy(&u, p, static_cast<std::size_t>(size));
  if (type == "I") {
    const int shift = 64 - 8 * static_cast<int>(size);
    v = static_cast<int64_t>(u << shift) >> shift;  // sign-extend
    return static_cast<double>(v);
  }
  return static_cast<double>(u);
}

/// The x and y of every point, from the data PCL's writer lays out (PCD v0.7): ascii, binary
/// (points one after another), binary_compressed (LZF, fields one after another).
std::vector<Eigen::Vector2d> readPcdPoints(const std::string& path, const std::string& data,
                                           const PcdLayout& L) {
  std::size_t ix = 0, iy = 0;
  long long ox = 0, oy = 0, off = 0;  // byte offsets of x and y in a point
  long long col = 0, cx = 0, cy = 0;
  for (std::size_t i = 0; i < L.names.size(); ++i) {
    if (L.names[i] == "x") {
      ix = i;
      ox = off;
      cx = col;
    }
    if (L.names[i] == "y") {
      iy = i;
      oy = off;
      cy = col;
    }
    off += L.sizes[i] * L.counts[i];
    col += L.counts[i];
  }
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(std::min<long long>(L.points, 10000000)));
  if (L.kind == "ascii") {
    std::istringstream is(data.substr(L.data_pos));
    std::string line;
    long long n = 0;
    while (n < L.points && std::getline(is, line)) {
      if (line.empty()) continue;
      std::istringstream ls(line);
      std::vector<double> v;
      double d;
      while (static_cast<long long>(v.size()) < col && ls >> d) v.push_back(d);
      if (static_cast<long long>(v.size()) != col) {
        throw InputError(path + ": corrupt PCD data (point " + std::to_string(n) + ")");
      }
      out.emplace_back(v[static_cast<std::size_t>(cx)], v[static_cast<std::size_t>(cy)]);
      ++n;
    }
    if (n != L.points) throw InputError(path + ": truncated PCD file (ascii points missing)");
    return out;
  }
  const char* base = data.data() + L.data_pos;
  std::string raw;
  if (L.kind == "binary_compressed") {
    uint32_t compressed = 0, size = 0;
    std::memcpy(&compressed, base, 4);
    std::memcpy(&size, base + 4, 4);
    raw.resize(size);
    if (size > 0 && pcl::lzfDecompress(base + 8, compressed, raw.data(), size) != size) {
      throw InputError(path + ": corrupt PCD data (LZF)");
    }
    // Fields one after another: field i's values start after all points of the fields before.
    long long fx = 0, fy = 0, acc = 0;
    for (std::size_t i = 0; i < L.names.size(); ++i) {
      if (i == ix) fx = acc;
      if (i == iy) fy = acc;
      acc += L.sizes[i] * L.counts[i] * L.points;
    }
    for (long long k = 0; k < L.points; ++k) {
      out.emplace_back(
          valueAt(raw.data() + fx + k * L.sizes[ix] * L.counts[ix], L.types[ix], L.sizes[ix]),
          valueAt(raw.data() + fy + k * L.sizes[iy] * L.counts[iy], L.types[iy], L.sizes[iy]));
    }
    return out;
  }
  for (long long k = 0; k < L.points; ++k) {
    const char* p = base + k * L.point_bytes;
    out.emplace_back(valueAt(p + ox, L.types[ix], L.sizes[ix]),
                     valueAt(p + oy, L.types[iy], L.sizes[iy]));
  }
  return out;
}

MapFile readPcd(const std::string& path, double res) {
  const std::string data = readAll(path);
  if (data.rfind("# .PCD", 0) != 0 && data.rfind("VERSION", 0) != 0 &&
      data.rfind("FIELDS", 0) != 0 && data.rfind('#', 0) != 0) {
    throw InputError(path + ": not a PCD file");
  }
  // PCL's reader trusts the header and the data (a fuzzed file makes it crash), so the header is
  // checked first and the points are read from the layout it describes.
  const PcdLayout layout = checkPcdHeader(path, data);
  const std::vector<Eigen::Vector2d> cloud = readPcdPoints(path, data, layout);
  MapFile m;
  m.path = path;
  m.format = "pcd";
  m.frame_id = frameFromComments(data.substr(0, std::min<std::size_t>(data.size(), 4096)));
  m.points = cloud.size();
  OccupancySlice s;
  s.resolution_m = res;
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  std::size_t finite = 0;
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) continue;
    ++finite;
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  if (finite > 0) {
    if (x1 - x0 > 1e5 * res || y1 - y0 > 1e5 * res) {
      throw InputError(path + ": PCD points span more than 100000 cells; use a coarser resolution");
    }
    // Far from the origin a double holds no cell of this size (a fuzzed file put a point at
    // 2e47 m: the origin rounded away from it by more than the span), and the cell count of such a
    // point does not fit an int.
    constexpr double kMaxCoordinateCells = 1e9;
    const double far = std::max({std::abs(x0), std::abs(x1), std::abs(y0), std::abs(y1)});
    if (far / res > kMaxCoordinateCells) {
      throw InputError(path + ": PCD point " + std::to_string(far) +
                       " m from the origin is more than " +
                       "1e9 cells away; not a map at this resolution");
    }
    s.origin_x_m = std::floor(x0 / res) * res;
    s.origin_y_m = std::floor(y0 / res) * res;
    s.width = static_cast<int>(std::floor((x1 - s.origin_x_m) / res)) + 1;
    s.height = static_cast<int>(std::floor((y1 - s.origin_y_m) / res)) + 1;
    // Each side may be long, but not both: the grid is held in memory.
    if (static_cast<double>(s.width) * s.height > kMaxSliceCells) {
      throw InputError(path + ": PCD points span " + std::to_string(s.width) + " x " +
                       std::to_string(s.height) +
                       " cells (more than 40 million); use a coarser resolution");
    }
    s.cells.assign(static_cast<std::size_t>(s.width) * s.height, -1);
    for (const auto& p : cloud) {
      if (!std::isfinite(p.x()) || !std::isfinite(p.y())) continue;
      const int col =
          std::clamp(static_cast<int>(std::floor((p.x() - s.origin_x_m) / res)), 0, s.width - 1);
      const int row =
          std::clamp(static_cast<int>(std::floor((p.y() - s.origin_y_m) / res)), 0, s.height - 1);
      s.cells[static_cast<std::size_t>(s.height - 1 - row) * s.width + col] = 100;
    }
  }
  m.grid = std::move(s);
  return m;
}

/// Checks a binary PGM's header and that its pixels are all there; returns width and height.
std::pair<int, int> checkPgm(const std::string& path) {
  const std::string data = readAll(path);
  std::size_t pos = 0;
  const auto token = [&]() {
    while (pos < data.size()) {
      if (data[pos] == '#') {
        while (pos < data.size() && data[pos] != '\n') ++pos;
      } else if (std::isspace(static_cast<unsigned char>(data[pos]))) {
        ++pos;
      } else {
        break;
      }
    }
    std::string t;
    while (pos < data.size() && !std::isspace(static_cast<unsigned char>(data[pos]))) {
      t += data[pos++];
      if (t.size() > 12) break;
    }
    return t;
  };
  if (token() != "P5") throw InputError(path + ": not a binary PGM image (no P5 header)");
  const auto number = [&](const char* what) {
    const std::string t = token();
    if (t.empty() || t.size() > 9 || t.find_first_not_of("0123456789") != std::string::npos) {
      throw InputError(path + ": corrupt PGM header (" + what + ")");
    }
    return std::stoi(t);
  };
  const int w = number("width"), h = number("height"), maxval = number("maxval");
  if (w <= 0 || h <= 0 || maxval != 255) {
    throw InputError(path + ": PGM must be 8-bit (maxval 255) with a positive size");
  }
  ++pos;  // the single whitespace before the pixels
  if (data.size() < pos + static_cast<std::size_t>(w) * h) {
    throw InputError(path + ": truncated PGM image (" + std::to_string(data.size() - pos) + " of " +
                     std::to_string(static_cast<long long>(w) * h) + " pixel bytes)");
  }
  return {w, h};
}

MapFile readMapServer(std::string yaml_path) {
  const ConfigNode root = ConfigNode::loadFile(yaml_path);
  const std::string image = root.pathOf("image");
  const std::string mode = root.choiceOr("mode", "trinary", {"trinary", "scale", "raw"});
  const double res = root.number("resolution", 1e-4, 1e3);
  const std::vector<double> origin = root.numbers("origin", 3, -1e9, 1e9);
  const int negate = root.integer("negate", 0, 1);
  const double occ = root.number("occupied_thresh", 0.0, 1.0);
  const double free = root.number("free_thresh", 0.0, 1.0);
  if (free >= occ) root.fail("free_thresh", "must be below occupied_thresh");
  root.finish();
  const auto [w, h] = checkPgm(image);
  const cv::Mat img = readImage(image, cv::IMREAD_GRAYSCALE);
  if (img.cols != w || img.rows != h) {
    throw InputError(image + ": OpenCV cannot read the PGM image");
  }
  MapFile m;
  m.path = yaml_path;
  m.format = "map_server";
  std::ifstream in(yaml_path);
  std::string head((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  m.frame_id = frameFromComments(head);
  OccupancySlice& s = m.grid;
  s.resolution_m = res;
  s.origin_x_m = origin[0];
  s.origin_y_m = origin[1];
  s.width = w;
  s.height = h;
  s.cells.resize(static_cast<std::size_t>(w) * h);
  for (int r = 0; r < h; ++r) {
    const uint8_t* p = img.ptr<uint8_t>(r);
    for (int c = 0; c < w; ++c) {
      // map_server: p = (255 - v) / 255 (v / 255 when negated).
      const double prob = negate ? p[c] / 255.0 : (255.0 - p[c]) / 255.0;
      int8_t v = -1;
      if (mode == "raw") {
        v = p[c] <= 100 ? static_cast<int8_t>(p[c]) : -1;
      } else if (prob > occ) {
        v = 100;
      } else if (prob < free) {
        v = 0;
      }
      s.cells[static_cast<std::size_t>(r) * w + c] = v;
    }
  }
  return m;
}

}  // namespace

MapFile readMapFile(const std::string& path, const MapReadOptions& options) {
  const std::string ext = extensionOf(path);
  if (ext == ".bt") return readBt(path, options.z_min_m, options.z_max_m);
  if (ext == ".pcd") return readPcd(path, options.cloud_resolution_m);
  if (ext == ".yaml" || ext == ".yml") return readMapServer(path);
  if (ext == ".pgm") {
    const std::string yaml = std::filesystem::path(path).replace_extension(".yaml").string();
    std::error_code ec;
    if (!std::filesystem::exists(yaml, ec)) {
      throw InputError(path + ": a PGM map needs its map_server YAML beside it (" + yaml +
                       ") for resolution and origin");
    }
    return readMapServer(yaml);
  }
  if (ext == ".ot") {
    throw InputError(path + ": full OctoMap (.ot) files are not read; write a binary .bt");
  }
  throw InputError(path + ": unknown map format '" + ext + "' (expected .bt, .pcd, .yaml or .pgm)");
}

Bounds boundsOf(const OccupancySlice& s) {
  return {s.origin_x_m, s.origin_y_m, s.origin_x_m + s.width * s.resolution_m,
          s.origin_y_m + s.height * s.resolution_m};
}

}  // namespace mmh::mapping
