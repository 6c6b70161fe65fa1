#include "mmh/sim/world.hpp"

#include <cmath>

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
}  // namespace

double World::illuminationAt(double t_s) const {
  double v = illumination;
  for (const auto& s : light_steps) {
    if (s.at_s <= t_s) v = s.illumination;
  }
  return v;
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
  }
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
      o.color = readColor(s, "color_rgb", station ? Rgb(90, 90, 100) : o.color);
      if (o.shape == Solid::Shape::kBox) {
        const auto sz = s.numbers("size_m", 3, 0.01, 100.0);
        o.size_m = {sz[0], sz[1], sz[2]};
      } else {
        o.radius_m = s.number("radius_m", 0.01, 50.0);
        o.height_m = s.number("height_m", 0.01, 50.0);
      }
      w.solids.push_back(o);
    }
  };
  readSolids("obstacles", false);
  readSolids("stations", true);
  return w;
}

}  // namespace mmh::sim
