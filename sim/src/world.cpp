#include "mmh/sim/world.hpp"

#include <algorithm>
#include <cmath>
#include <random>

namespace mmh::sim {

double FloorMark::boundingRadius() const {
  return shape == Shape::kRing ? outer_radius_m : 0.5 * std::hypot(length_m, width_m);
}

const FloorMark* World::findMark(const std::string& name) const {
  for (const auto& m : marks) {
    if (m.name == name) return &m;
  }
  return nullptr;
}

const PlaceFixture* World::findFixture(const std::string& station) const {
  for (const PlaceFixture& f : fixtures) {
    if (f.station == station) return &f;
  }
  return nullptr;
}

const Solid* World::findStation(const std::string& name) const {
  for (const auto& s : solids) {
    if (s.is_station && s.name == name) return &s;
  }
  return nullptr;
}

namespace {
Rgb readColor(const ConfigNode& n, const std::string& key, const Rgb& fallback) {
  if (!n.has(key)) return fallback;
  const auto c = n.numbers(key, 3, 0.0, 255.0);
  return {c[0], c[1], c[2]};
}
Pose2 readPose2(const ConfigNode& n) {
  const auto xy = n.numbers("xy", 2, -1e4, 1e4);
  return {xy[0], xy[1], deg2rad(n.numberOr("yaw_deg", 0.0, -360.0, 360.0))};
}
/// A station's colour when its entry gives none.
Rgb stationColor() { return {90, 90, 100}; }

/// Lines and arcs from a start pose, integrated exactly per sample.
DesignatedPath readPathSegments(const ConfigNode& path) {
  DesignatedPath dp;
  Pose2 X = readPose2(path.child("start"));
  dp.samples.push_back(X);
  dp.s_m.push_back(0.0);
  for (const ConfigNode& seg : path.list("segments")) {
    double len = 0.0, curvature = 0.0;
    if (seg.has("kink_deg")) {
      // The tape turns on the spot (a corner without an arc, as where a branch leaves).
      X.yaw = wrapAngle(X.yaw + deg2rad(seg.number("kink_deg", -179.0, 179.0)));
      continue;
    }
    if (seg.has("line_m")) {
      len = seg.number("line_m", 1e-3, 1e3);
    } else {
      const double angle = deg2rad(seg.number("arc_deg", -720.0, 720.0));
      const double radius = seg.number("radius_m", 0.05, 1e3);
      len = std::abs(angle) * radius;
      curvature = (angle >= 0.0 ? 1.0 : -1.0) / radius;
    }
    const int n = std::max(1, static_cast<int>(std::lround(len / dp.sample_m)));
    const double ds = len / n;
    for (int i = 0; i < n; ++i) {
      const double dyaw = curvature * ds;
      if (std::abs(dyaw) < 1e-12) {
        X = {X.x + ds * std::cos(X.yaw), X.y + ds * std::sin(X.yaw), X.yaw};
      } else {
        const double r = 1.0 / curvature;
        X = {X.x + r * (std::sin(X.yaw + dyaw) - std::sin(X.yaw)),
             X.y - r * (std::cos(X.yaw + dyaw) - std::cos(X.yaw)), X.yaw + dyaw};
      }
      dp.samples.push_back(X);
      dp.s_m.push_back(dp.s_m.back() + ds);
    }
  }
  return dp;
}

/// `strips: {from_m, spacing_m, to_m}` laid along a path.
void readStrips(const ConfigNode& path, const DesignatedPath& dp, const MarkDefaults& defaults,
                World* w) {
  if (!path.has("strips")) return;
  const double length = dp.length();
  const ConfigNode st = path.child("strips");
  const double from = st.number("from_m", 0.0, 1e4);
  const double spacing = st.number("spacing_m", 0.05, 100.0);
  const double to = st.numberOr("to_m", length, 0.0, 1e4);
  if (to > length + 1e-9) st.fail("to_m", "lies beyond the path's end");
  for (double s = from; s <= to + 1e-9; s += spacing) {
    FloorMark k;
    k.X_WK = dp.at(s);
    k.length_m = defaults.strip_length_m;
    k.width_m = defaults.strip_width_m;
    w->marks.push_back(k);
  }
}

/// `world.path`: the curve, and the strips, ring and station laid along it.
void readPath(const ConfigNode& path, const MarkDefaults& defaults, World* w) {
  w->path = readPathSegments(path);
  const double length = w->path.length();
  const auto atChecked = [&](const ConfigNode& n, const std::string& key) {
    const double s = n.number(key, 0.0, 1e4);
    if (s > length + 1e-9) {
      n.fail(key, "lies beyond the path's end (" + std::to_string(length) + " m)");
    }
    return w->path.at(s);
  };
  readStrips(path, w->path, defaults, w);
  if (path.has("ring")) {
    const ConfigNode r = path.child("ring");
    FloorMark k;
    k.shape = FloorMark::Shape::kRing;
    k.name = r.string("name");
    k.X_WK = atChecked(r, "at_m");
    k.outer_radius_m = r.number("outer_radius_m", 0.01, 5.0);
    k.inner_radius_m = defaults.ring_inner_ratio * k.outer_radius_m;
    w->marks.push_back(k);
  }
  if (path.has("station")) {
    const ConfigNode st = path.child("station");
    Solid o;
    o.is_station = true;
    o.name = st.string("name");
    o.X_WS = atChecked(st, "at_m");
    o.color = stationColor();
    const auto sz = st.numbers("size_m", 3, 0.01, 100.0);
    o.size_m = {sz[0], sz[1], sz[2]};
    w->solids.push_back(o);
  }
}
}  // namespace

Pose2 DesignatedPath::at(double s) const {
  if (samples.empty()) return {};
  const auto it = std::upper_bound(s_m.begin(), s_m.end(), s);
  if (it == s_m.begin()) return samples.front();
  if (it == s_m.end()) return samples.back();
  const std::size_t i = static_cast<std::size_t>(it - s_m.begin()) - 1;
  const double w = (s - s_m[i]) / (s_m[i + 1] - s_m[i]);
  const Pose2& a = samples[i];
  const Pose2& b = samples[i + 1];
  return {a.x + w * (b.x - a.x), a.y + w * (b.y - a.y),
          wrapAngle(a.yaw + w * wrapAngle(b.yaw - a.yaw))};
}

double World::illuminationAt(double t_s) const {
  double v = illumination;
  for (const auto& s : light_steps) {
    if (s.at_s <= t_s) v = s.illumination;
  }
  return v;
}

Eigen::Vector2d Walker::at(double walked_s) const {
  const Eigen::Vector2d d = to_W - from_W;
  const double len = d.norm();
  if (len < 1e-9 || walked_s <= 0.0) return walked_s <= 0.0 ? from_W : to_W;
  return from_W + std::min(1.0, speed_mps * walked_s / len) * d;
}

World loadWorld(const ConfigNode& node, const MarkDefaults& defaults) {
  World w;
  if (node.has("floor")) {
    const ConfigNode f = node.child("floor");
    w.floor.color = readColor(f, "color_rgb", w.floor.color);
    w.floor.texture_amplitude = f.numberOr("texture_amplitude", w.floor.texture_amplitude, 0, 100);
    w.floor.texture_cell_m = f.numberOr("texture_cell_m", w.floor.texture_cell_m, 1e-3, 1.0);
    if (f.has("tilt_deg")) {
      const auto t = f.numbers("tilt_deg", 2, -5.0, 5.0);
      w.floor.tilt_x_rad = deg2rad(t[0]);
      w.floor.tilt_y_rad = deg2rad(t[1]);
    }
    if (f.has("glare")) {
      const ConfigNode g = f.child("glare");
      w.floor.glare = g.number("strength", 0.0, 255.0);
      w.floor.glare_shininess = g.numberOr("shininess", w.floor.glare_shininess, 1.0, 10000.0);
      w.floor.light_spacing_m = g.numberOr("light_spacing_m", w.floor.light_spacing_m, 0.5, 50.0);
      w.floor.light_height_m = g.numberOr("light_height_m", w.floor.light_height_m, 2.0, 30.0);
      if (g.has("light_origin_xy_m")) {
        const auto o = g.numbers("light_origin_xy_m", 2, -1e4, 1e4);
        w.floor.light_origin_xy_m = {o[0], o[1]};
      }
    }
  }
  w.mark_wear = node.numberOr("mark_wear", 0.0, 0.0, 0.5);
  if (node.has("dirt")) {
    for (const ConfigNode& d : node.list("dirt")) {
      Dirt dirt;
      const auto xy = d.numbers("xy", 2, -1e4, 1e4);
      dirt.p_W = {xy[0], xy[1]};
      dirt.radius_m = d.number("radius_m", 0.001, 5.0);
      dirt.color = readColor(d, "color_rgb", dirt.color);
      w.dirt.push_back(dirt);
    }
  }
  if (node.has("light_steps")) {
    double last = -1.0;
    for (const ConfigNode& l : node.list("light_steps")) {
      LightStep step{l.number("at_s", 0.0, 1e5), l.number("illumination", 0.05, 5.0)};
      if (step.at_s < last) l.fail("at_s", "light steps must be in time order");
      last = step.at_s;
      w.light_steps.push_back(step);
    }
  }
  if (node.has("walkers")) {
    for (const ConfigNode& n : node.list("walkers")) {
      Walker k;
      k.name = n.stringOr("name", "walker " + std::to_string(w.walkers.size() + 1));
      const auto from = n.numbers("from", 2, -1e4, 1e4);
      const auto to = n.numbers("to", 2, -1e4, 1e4);
      k.from_W = {from[0], from[1]};
      k.to_W = {to[0], to[1]};
      k.speed_mps = n.numberOr("speed_mps", k.speed_mps, 0.01, 5.0);
      if (n.has("trigger")) {
        if (n.has("start_s")) n.fail("start_s", "a walker sets off at start_s or by its trigger");
        const ConfigNode t = n.child("trigger");
        const auto xy = t.numbers("xy", 2, -1e4, 1e4);
        k.trigger_W = Eigen::Vector2d(xy[0], xy[1]);
        k.trigger_radius_m = t.numberOr("radius_m", k.trigger_radius_m, 0.01, 100.0);
      } else {
        k.start_s = n.numberOr("start_s", k.start_s, 0.0, 1e5);
      }
      k.radius_m = n.numberOr("radius_m", k.radius_m, 0.05, 2.0);
      k.height_m = n.numberOr("height_m", k.height_m, 0.1, 3.0);
      k.color = readColor(n, "color_rgb", k.color);
      w.walkers.push_back(k);
    }
  }
  w.wall_color = readColor(node, "wall_color_rgb", w.wall_color);
  w.illumination = node.numberOr("illumination", w.illumination, 0.05, 5.0);
  if (node.has("marks")) {
    for (const ConfigNode& m : node.list("marks")) {
      FloorMark k;
      const std::string type = m.choice("type", {"strip", "ring"});
      k.shape = type == "ring" ? FloorMark::Shape::kRing : FloorMark::Shape::kStrip;
      k.name = m.stringOr("name", "");
      k.X_WK = readPose2(m);
      k.color = readColor(m, "color_rgb", k.color);
      if (k.shape == FloorMark::Shape::kStrip) {
        k.length_m = m.numberOr("length_m", defaults.strip_length_m, 0.01, 10.0);
        k.width_m = m.numberOr("width_m", defaults.strip_width_m, 0.005, 10.0);
      } else {
        k.outer_radius_m = m.numberOr("outer_radius_m", k.outer_radius_m, 0.01, 5.0);
        k.inner_radius_m =
            m.numberOr("inner_radius_m", defaults.ring_inner_ratio * k.outer_radius_m, 0.0, 5.0);
        if (k.inner_radius_m >= k.outer_radius_m) {
          m.fail("inner_radius_m", "must be smaller than outer_radius_m");
        }
      }
      w.marks.push_back(k);
    }
  }
  const auto readSolids = [&](const std::string& key, bool station) {
    if (!node.has(key)) return;
    for (const ConfigNode& s : node.list(key)) {
      Solid o;
      o.is_station = station;
      const std::string type =
          station ? s.choiceOr("type", "box", {"box"}) : s.choice("type", {"box", "cylinder"});
      o.shape = type == "cylinder" ? Solid::Shape::kCylinder : Solid::Shape::kBox;
      o.name = s.stringOr("name", "");
      o.X_WS = readPose2(s);
      o.color = readColor(s, "color_rgb", station ? stationColor() : o.color);
      if (o.shape == Solid::Shape::kBox) {
        const auto sz = s.numbers("size_m", 3, 0.01, 100.0);
        o.size_m = {sz[0], sz[1], sz[2]};
      } else {
        o.radius_m = s.number("radius_m", 0.01, 50.0);
        o.height_m = s.number("height_m", 0.01, 50.0);
      }
      if (station && s.has("dock")) {
        const ConfigNode d = s.child("dock");
        o.has_dock = true;
        o.X_WB_dock = readPose2(d.child("pose"));
        o.X_WD = readPose2(d.child("mark"));
        FloorMark k;
        k.name = o.name + "_docking_mark";
        k.docking = true;
        k.X_WK = o.X_WD;
        k.length_m = defaults.docking_mark_length_m;
        k.width_m = defaults.docking_mark_width_m;
        w.marks.push_back(k);
      }
      w.solids.push_back(o);
    }
  };
  if (node.has("workpieces")) {
    for (const ConfigNode& n : node.list("workpieces")) {
      Workpiece wp;
      wp.name = n.stringOr("name", wp.name);
      const auto xyz = n.numbers("xyz", 3, -1e4, 1e4);
      const auto rpy = n.numbers("rpy_deg", 3, -180.0, 180.0);
      wp.X_WP =
          makePose({xyz[0], xyz[1], xyz[2]}, deg2rad(rpy[0]), deg2rad(rpy[1]), deg2rad(rpy[2]));
      const auto sz = n.numbers("size_m", 3, 0.005, 2.0);
      wp.size_m = {sz[0], sz[1], sz[2]};
      wp.color = readColor(n, "color_rgb", wp.color);
      wp.top_color = readColor(n, "top_color_rgb", wp.top_color);
      wp.grasp_depth_m = n.numberOr("grasp_depth_m", wp.grasp_depth_m, 0.0, sz[2]);
      w.workpieces.push_back(wp);
    }
  }
  readSolids("obstacles", false);
  readSolids("stations", true);
  if (node.has("fixtures")) {
    for (const ConfigNode& n : node.list("fixtures")) {
      PlaceFixture f;
      f.name = n.stringOr("name", "fixture");
      f.station = n.string("station");
      if (!w.findStation(f.station))
        n.fail("station", "no station '" + f.station + "' in the world");
      const auto xyz = n.numbers("xyz", 3, -1e4, 1e4);
      f.plate.name = f.name;
      f.plate.X_WP =
          makePose({xyz[0], xyz[1], xyz[2]}, 0.0, 0.0, deg2rad(n.number("yaw_deg", -360.0, 360.0)));
      const auto sz = n.numbers("size_m", 3, 0.001, 2.0);
      f.plate.size_m = {sz[0], sz[1], sz[2]};
      f.plate.color = f.plate.top_color = readColor(n, "color_rgb", Rgb(50, 160, 70));
      w.fixtures.push_back(f);
    }
  }
  if (node.has("path")) readPath(node.child("path"), defaults, &w);
  if (node.has("branches")) {
    for (const ConfigNode& b : node.list("branches")) {
      w.branches.push_back(readPathSegments(b));
      readStrips(b, w.branches.back(), defaults, &w);
    }
  }
  return w;
}

World wornMarks(World w, uint64_t seed) {
  if (w.mark_wear <= 0.0) return w;
  std::mt19937_64 rng(seed ^ 0x776561724d61726bULL);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const double fade = 0.5 * w.mark_wear;
  for (FloorMark& m : w.marks) {
    if (m.docking) continue;
    m.color = (1.0 - fade) * m.color + fade * w.floor.color;
    const bool ring = m.shape == FloorMark::Shape::kRing;
    const double area =
        ring ? kPi * (m.outer_radius_m * m.outer_radius_m - m.inner_radius_m * m.inner_radius_m)
             : m.length_m * m.width_m;
    // A point inside the mark, uniform over its area (the ring's by rejection).
    const auto inside = [&]() -> Eigen::Vector2d {
      if (!ring) {
        return {(unit(rng) - 0.5) * m.length_m, (unit(rng) - 0.5) * m.width_m};
      }
      for (;;) {
        const Eigen::Vector2d p((2.0 * unit(rng) - 1.0) * m.outer_radius_m,
                                (2.0 * unit(rng) - 1.0) * m.outer_radius_m);
        if (p.norm() <= m.outer_radius_m && p.norm() >= m.inner_radius_m) return p;
      }
    };
    for (double scuffed = 0.0; scuffed < w.mark_wear * area;) {
      Dirt d;
      d.radius_m = 0.004 + 0.006 * unit(rng);
      const Eigen::Vector2d p_K = inside();
      const Pose2 X_KP{p_K.x(), p_K.y(), 0.0};
      const Pose2 X_WP = m.X_WK * X_KP;
      d.p_W = {X_WP.x, X_WP.y};
      d.color = w.floor.color;
      w.dirt.push_back(d);
      scuffed += kPi * d.radius_m * d.radius_m;
    }
  }
  return w;
}

}  // namespace mmh::sim
