#include "map_tool.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "mmh/common/error.hpp"

namespace mmh::app {

std::vector<std::string> writeMapDumps(const mapping::ObstacleMap& map, const std::string& stem) {
  std::vector<std::string> files;
  map.writeBt(stem + ".bt");
  files.push_back(stem + ".bt");
  if (map.cloudSize() > 0) {
    map.writePcd(stem + ".pcd");
    files.push_back(stem + ".pcd");
  }
  map.writeSlice(stem);
  files.push_back(stem + ".pgm");
  files.push_back(stem + ".yaml");
  return files;
}

nlohmann::json mapInfoJson(const mapping::MapFile& m) {
  const mapping::CellCounts c = mapping::countCells(m.grid);
  const mapping::Bounds b = mapping::boundsOf(m.grid);
  nlohmann::json j;
  j["file"] = m.path;
  j["format"] = m.format;
  j["frame_id"] = m.frame_id.empty() ? nlohmann::json(nullptr) : nlohmann::json(m.frame_id);
  j["resolution_m"] = m.grid.resolution_m;
  j["size_cells"] = {m.grid.width, m.grid.height};
  j["bounds_m"] = {{"x", {b.x0, b.x1}}, {"y", {b.y0, b.y1}}};
  j["cells"] = {{"occupied", c.occupied}, {"free", c.free}, {"unknown", c.unknown}};
  if (m.format == "pcd") j["points"] = m.points;
  if (m.format == "octomap-bt") j["tree_nodes"] = m.tree_nodes;
  return j;
}

std::string mapInfoText(const mapping::MapFile& m) {
  const mapping::CellCounts c = mapping::countCells(m.grid);
  const mapping::Bounds b = mapping::boundsOf(m.grid);
  char buf[1024];
  std::snprintf(buf, sizeof(buf),
                "%s\n  format      %s\n  frame       %s\n  resolution  %.4g m\n  size        %d x "
                "%d cells\n  bounds      x [%.3f, %.3f] m, y [%.3f, %.3f] m\n  cells       %ld "
                "occupied, %ld free, %ld unknown\n",
                m.path.c_str(), m.format.c_str(),
                m.frame_id.empty() ? "(not named)" : m.frame_id.c_str(), m.grid.resolution_m,
                m.grid.width, m.grid.height, b.x0, b.x1, b.y0, b.y1, c.occupied, c.free, c.unknown);
  std::string out = buf;
  if (m.format == "pcd") out += "  points      " + std::to_string(m.points) + "\n";
  if (m.format == "octomap-bt") out += "  tree nodes  " + std::to_string(m.tree_nodes) + "\n";
  return out;
}

std::vector<Eigen::Vector2d> readOdometryPath(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw InputError(csv_path + ": cannot open trajectory file");
  std::string header;
  std::getline(in, header);
  std::vector<std::string> cols;
  {
    std::istringstream hs(header);
    std::string c;
    while (std::getline(hs, c, ',')) cols.push_back(c);
  }
  const auto col = [&](const std::string& name) {
    const auto it = std::find(cols.begin(), cols.end(), name);
    if (it == cols.end()) {
      throw InputError(csv_path + ": no column '" + name +
                       "' (a trajectory.csv written by mmh run is expected)");
    }
    return static_cast<std::size_t>(it - cols.begin());
  };
  const std::size_t cx = col("x_odom_m"), cy = col("y_odom_m");
  std::vector<Eigen::Vector2d> path;
  std::string line;
  int n = 1;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::istringstream ls(line);
    std::string v;
    while (std::getline(ls, v, ',')) f.push_back(v);
    if (f.size() <= std::max(cx, cy)) {
      throw InputError(csv_path + ":" + std::to_string(n) + ": too few columns");
    }
    try {
      path.emplace_back(std::stod(f[cx]), std::stod(f[cy]));
    } catch (const std::exception&) {
      throw InputError(csv_path + ":" + std::to_string(n) + ": x_odom_m/y_odom_m is not a number");
    }
  }
  return path;
}

namespace {

int autoScale(const mapping::OccupancySlice& s, int scale) {
  if (scale > 0) return scale;
  const int longer = std::max(1, std::max(s.width, s.height));
  return std::clamp(800 / longer, 1, 20);
}

cv::Vec3b shade(int8_t c) {
  if (c == 100) return {0, 0, 0};
  if (c == 0) return {254, 254, 254};
  return {205, 205, 205};
}

cv::Mat paint(const mapping::OccupancySlice& s, int k,
              const std::function<cv::Vec3b(std::size_t)>& colour) {
  cv::Mat img(std::max(1, s.height * k), std::max(1, s.width * k), CV_8UC3,
              cv::Scalar(205, 205, 205));
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < s.width; ++c) {
      const cv::Vec3b v = colour(static_cast<std::size_t>(r) * s.width + c);
      img(cv::Rect(c * k, r * k, k, k)).setTo(cv::Scalar(v[0], v[1], v[2]));
    }
  }
  return img;
}

void drawScaleBar(cv::Mat& img, const mapping::OccupancySlice& s, int k) {
  const int len = static_cast<int>(std::lround(1.0 / s.resolution_m * k));  // 1 m
  if (len < 4 || len > img.cols - 20 || img.rows < 30) return;
  const cv::Point a(10, img.rows - 12), b(10 + len, img.rows - 12);
  cv::line(img, a, b, cv::Scalar(255, 0, 0), 2);
  cv::putText(img, "1 m", a + cv::Point(0, -5), cv::FONT_HERSHEY_SIMPLEX, 0.4,
              cv::Scalar(255, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

cv::Mat renderMap(const mapping::OccupancySlice& s, const std::vector<Eigen::Vector2d>* path,
                  int scale) {
  const int k = autoScale(s, scale);
  cv::Mat img = paint(s, k, [&](std::size_t i) { return shade(s.cells[i]); });
  if (path && !path->empty()) {
    std::vector<cv::Point> pts;
    for (const auto& p : *path) {
      pts.emplace_back(
          static_cast<int>(std::lround((p.x() - s.origin_x_m) / s.resolution_m * k)),
          static_cast<int>(std::lround((s.height - (p.y() - s.origin_y_m) / s.resolution_m) * k)));
    }
    cv::polylines(img, pts, false, cv::Scalar(0, 0, 230), 2, cv::LINE_AA);
    cv::circle(img, pts.front(), 4, cv::Scalar(0, 170, 0), cv::FILLED);
    cv::circle(img, pts.back(), 4, cv::Scalar(230, 0, 0), cv::FILLED);
  }
  drawScaleBar(img, s, k);
  return img;
}

namespace {

mapping::OccupancySlice resample(const mapping::OccupancySlice& s, double ox, double oy, int w,
                                 int h) {
  mapping::OccupancySlice out;
  out.resolution_m = s.resolution_m;
  out.origin_x_m = ox;
  out.origin_y_m = oy;
  out.width = w;
  out.height = h;
  out.cells.assign(static_cast<std::size_t>(w) * h, -1);
  const int dc = static_cast<int>(std::lround((s.origin_x_m - ox) / s.resolution_m));
  const int dr = static_cast<int>(std::lround((s.origin_y_m - oy) / s.resolution_m));
  for (int r = 0; r < s.height; ++r) {
    for (int c = 0; c < s.width; ++c) {
      const int row_from_bottom = s.height - 1 - r + dr, col = c + dc;
      out.cells[static_cast<std::size_t>(h - 1 - row_from_bottom) * w + col] = s.at(c, r);
    }
  }
  return out;
}

}  // namespace

MapDiff diffMaps(const mapping::MapFile& a, const mapping::MapFile& b) {
  const double r = a.grid.resolution_m;
  if (std::abs(r - b.grid.resolution_m) > 1e-9 * std::max(1.0, r)) {
    throw InputError(b.path + ": resolution " + std::to_string(b.grid.resolution_m) +
                     " m differs from " + a.path + "'s " + std::to_string(r) +
                     " m; diff needs maps on the same grid");
  }
  for (const double d :
       {(a.grid.origin_x_m - b.grid.origin_x_m) / r, (a.grid.origin_y_m - b.grid.origin_y_m) / r}) {
    if (std::abs(d - std::round(d)) > 1e-4) {
      throw InputError(b.path + ": its cells are not aligned with " + a.path +
                       "'s (origins differ by a fraction of a cell)");
    }
  }
  const mapping::Bounds ba = mapping::boundsOf(a.grid), bb = mapping::boundsOf(b.grid);
  const double x0 = std::min(ba.x0, bb.x0), y0 = std::min(ba.y0, bb.y0);
  const double x1 = std::max(ba.x1, bb.x1), y1 = std::max(ba.y1, bb.y1);
  const int w = static_cast<int>(std::lround((x1 - x0) / r));
  const int h = static_cast<int>(std::lround((y1 - y0) / r));
  MapDiff d;
  d.a = resample(a.grid, x0, y0, w, h);
  d.b = resample(b.grid, x0, y0, w, h);
  for (std::size_t i = 0; i < d.a.cells.size(); ++i) {
    const int8_t p = d.a.cells[i], q = d.b.cells[i];
    ++d.compared;
    if (p == q) continue;
    ++d.changed;
    if (p == 0 && q == 100) ++d.free_to_occupied;
    if (p == 100 && q == 0) ++d.occupied_to_free;
    if (p == -1 && q == 0) ++d.unknown_to_free;
    if (p == -1 && q == 100) ++d.unknown_to_occupied;
    if (p == 0 && q == -1) ++d.free_to_unknown;
    if (p == 100 && q == -1) ++d.occupied_to_unknown;
  }
  return d;
}

nlohmann::json mapDiffJson(const MapDiff& d) {
  return {{"cells_compared", d.compared},           {"cells_changed", d.changed},
          {"free_to_occupied", d.free_to_occupied}, {"occupied_to_free", d.occupied_to_free},
          {"unknown_to_free", d.unknown_to_free},   {"unknown_to_occupied", d.unknown_to_occupied},
          {"free_to_unknown", d.free_to_unknown},   {"occupied_to_unknown", d.occupied_to_unknown}};
}

cv::Mat renderDiff(const MapDiff& d, int scale) {
  const int k = autoScale(d.b, scale);
  cv::Mat img = paint(d.b, k, [&](std::size_t i) {
    const int8_t p = d.a.cells[i], q = d.b.cells[i];
    if (p == q) {
      const cv::Vec3b s = shade(q);  // unchanged: dimmed
      return cv::Vec3b(static_cast<uint8_t>(128 + s[0] / 2), static_cast<uint8_t>(128 + s[1] / 2),
                       static_cast<uint8_t>(128 + s[2] / 2));
    }
    if (q == 100) return cv::Vec3b(0, 0, 220);  // became occupied: red
    if (q == 0) return cv::Vec3b(0, 180, 0);    // became free: green
    return cv::Vec3b(0, 140, 255);              // became unknown: orange
  });
  drawScaleBar(img, d.b, k);
  return img;
}

}  // namespace mmh::app
