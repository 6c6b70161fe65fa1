#include "mmh/scenario/faults.hpp"

#include <algorithm>
#include <cstdio>
#include <random>

namespace mmh::sim {

namespace {

TimedFault loadTimed(const ConfigNode& root, const std::string& key, double max_duration_s) {
  TimedFault f;
  if (!root.has(key)) return f;
  const ConfigNode n = root.child(key);
  f.probability = n.number("probability", 0.0, 1.0);
  f.at_s = loadRange(n, "at_s", 0.0, 1e5);
  if (!f.at_s.set) n.fail("at_s", "missing: [earliest, latest] simulated seconds");
  if (max_duration_s > 0.0) {
    f.duration_s = loadRange(n, "duration_s", 0.0, max_duration_s);
    if (!f.duration_s.set) n.fail("duration_s", "missing: [shortest, longest] seconds");
  }
  return f;
}

class Draw {
 public:
  explicit Draw(uint64_t seed) : rng_(seed * 0xD1B54A32D192ED03ULL ^ 0x6661756c7473ULL) {}
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  double in(const Range& r) { return r.set ? uniform(r.lo, r.hi) : r.lo; }
  /// Whether the fault happens on this seed (always one draw, so later faults draw the same
  /// whatever this one's probability).
  bool happens(double probability) { return uniform(0.0, 1.0) < probability; }
  int index(int n) { return std::uniform_int_distribution<int>(0, n - 1)(rng_); }

 private:
  std::mt19937_64 rng_;
};

/// Where a person may cross the route: a point on it and the route's direction there.
std::vector<Pose2> crossings(const World& w) {
  std::vector<Pose2> out;
  if (!w.path.empty()) {
    // The designated path between 15% and 85% of its length (not on the start, not in the stop).
    for (double f = 0.15; f <= 0.85 + 1e-9; f += 0.05)
      out.push_back(w.path.at(f * w.path.length()));
    return out;
  }
  for (const FloorMark& m : w.marks) {
    if (m.shape == FloorMark::Shape::kStrip && !m.docking) out.push_back(m.X_WK);
  }
  return out;
}

}  // namespace

FaultProfile loadFaultProfile(const std::string& path) {
  const ConfigNode root = ConfigNode::loadFile(path);
  FaultProfile p;
  p.file = path;
  p.frame_drop_rate = loadRange(root, "frame_drop_rate", 0.0, 0.5);
  p.camera_stall = loadTimed(root, "camera_stall", 5.0);
  p.light_step = loadTimed(root, "light_step", 0.0);
  if (root.has("light_step")) {
    p.light_step_illumination = loadRange(root.child("light_step"), "illumination", 0.05, 5.0);
    if (!p.light_step_illumination.set) {
      root.child("light_step").fail("illumination", "missing: [low, high] times the scenario's");
    }
  }
  p.slip_burst = loadTimed(root, "slip_burst", 30.0);
  if (root.has("slip_burst")) {
    p.slip_burst_sigma = loadRange(root.child("slip_burst"), "sigma", 0.0, 0.5);
    if (!p.slip_burst_sigma.set) root.child("slip_burst").fail("sigma", "missing: [low, high]");
  }
  p.stuck_wheel = loadTimed(root, "stuck_wheel", 5.0);
  p.joint_stall = loadTimed(root, "joint_stall", 10.0);
  if (root.has("walker")) {
    const ConfigNode n = root.child("walker");
    p.walker_probability = n.number("probability", 0.0, 1.0);
    p.walker_speed_mps = loadRange(n, "speed_mps", 0.1, 3.0);
    p.walker_side_m = loadRange(n, "side_m", 0.5, 10.0);
    p.walker_lead_m = loadRange(n, "lead_m", -5.0, 5.0);
    for (const char* k : {"speed_mps", "side_m", "lead_m"}) {
      if (!n.has(k)) n.fail(k, "missing: [low, high]");
    }
    p.robot_speed_mps = n.number("robot_speed_mps", 0.05, 2.0);
  }
  root.finish();
  return p;
}

Scenario withFaults(const Scenario& sc, const FaultProfile& p, uint64_t seed) {
  Scenario s = sc;
  Draw d(seed);
  if (p.frame_drop_rate.set) s.sim.sensor.frame_drop_rate = d.in(p.frame_drop_rate);
  // Each fault: whether, when, how long, then its own values; always the same draws.
  const auto timed = [&](const TimedFault& f, double* at, double* duration) {
    const bool on = d.happens(f.probability);
    *at = d.in(f.at_s);
    *duration = d.in(f.duration_s);
    return on;
  };
  double at = 0.0, dur = 0.0;
  if (timed(p.camera_stall, &at, &dur)) s.sim.sensor.stalls.push_back({at, dur});
  {
    const bool on = timed(p.light_step, &at, &dur);
    const double k = d.in(p.light_step_illumination);
    if (on) {
      LightStep step{at, std::clamp(k * s.world.illuminationAt(at), 0.05, 5.0)};
      auto& steps = s.world.light_steps;
      steps.insert(
          std::upper_bound(steps.begin(), steps.end(), step,
                           [](const LightStep& a, const LightStep& b) { return a.at_s < b.at_s; }),
          step);
    }
  }
  {
    const bool on = timed(p.slip_burst, &at, &dur);
    const double sigma = d.in(p.slip_burst_sigma);
    if (on) s.sim.slip_bursts.push_back({at, dur, sigma});
  }
  {
    const bool on = timed(p.stuck_wheel, &at, &dur);
    const bool left = d.happens(0.5);
    if (on) s.sim.stuck_wheels.push_back({at, dur, left});
  }
  {
    const bool on = timed(p.joint_stall, &at, &dur);
    const int joint = d.index(std::max(1, sc.robot.arm.dof()));
    if (on) s.sim.joint_stalls.push_back({at, dur, joint});
  }
  {
    const bool on = d.happens(p.walker_probability);
    const double speed = d.in(p.walker_speed_mps), side = d.in(p.walker_side_m);
    const double lead = d.in(p.walker_lead_m);
    const bool from_left = d.happens(0.5);
    const std::vector<Pose2> where = crossings(s.world);
    const int i = d.index(std::max<int>(1, static_cast<int>(where.size())));
    if (on && !where.empty()) {
      const Pose2& X = where[static_cast<std::size_t>(i)];
      const Eigen::Vector2d c(X.x, X.y), n(-std::sin(X.yaw), std::cos(X.yaw));
      Walker w;
      w.name = "walker";
      w.from_W = c + (from_left ? side : -side) * n;
      w.to_W = c - (from_left ? side : -side) * n;
      w.speed_mps = speed;
      w.trigger_W = c;
      w.trigger_radius_m = std::max(0.3, p.robot_speed_mps * side / speed + lead);
      s.world.walkers.push_back(w);
    }
  }
  s.faults_injected = describeFaults(s, sc);
  return s;
}

std::string describeFaults(const Scenario& f, const Scenario& o) {
  std::string out;
  char buf[200];
  const auto add = [&](const char* text) {
    if (!out.empty()) out += "; ";
    out += text;
  };
  if (f.sim.sensor.frame_drop_rate != o.sim.sensor.frame_drop_rate) {
    std::snprintf(buf, sizeof(buf), "frame drops %.1f%%", 100.0 * f.sim.sensor.frame_drop_rate);
    add(buf);
  }
  for (std::size_t i = o.sim.sensor.stalls.size(); i < f.sim.sensor.stalls.size(); ++i) {
    const CameraStall& c = f.sim.sensor.stalls[i];
    std::snprintf(buf, sizeof(buf), "camera stall at %.1f s for %.2f s", c.at_s, c.duration_s);
    add(buf);
  }
  if (f.world.light_steps.size() > o.world.light_steps.size()) {
    for (const LightStep& l : f.world.light_steps) {
      const bool old = std::any_of(o.world.light_steps.begin(), o.world.light_steps.end(),
                                   [&](const LightStep& k) { return k.at_s == l.at_s; });
      if (old) continue;
      std::snprintf(buf, sizeof(buf), "light to %.2f at %.1f s", l.illumination, l.at_s);
      add(buf);
    }
  }
  for (std::size_t i = o.sim.slip_bursts.size(); i < f.sim.slip_bursts.size(); ++i) {
    const SlipBurst& b = f.sim.slip_bursts[i];
    std::snprintf(buf, sizeof(buf), "slip sigma %.2f at %.1f s for %.1f s", b.sigma, b.at_s,
                  b.duration_s);
    add(buf);
  }
  for (std::size_t i = o.sim.stuck_wheels.size(); i < f.sim.stuck_wheels.size(); ++i) {
    const StuckWheel& w = f.sim.stuck_wheels[i];
    std::snprintf(buf, sizeof(buf), "%s wheel stuck at %.1f s for %.2f s",
                  w.left ? "left" : "right", w.at_s, w.duration_s);
    add(buf);
  }
  for (std::size_t i = o.sim.joint_stalls.size(); i < f.sim.joint_stalls.size(); ++i) {
    const JointStall& j = f.sim.joint_stalls[i];
    std::snprintf(buf, sizeof(buf), "joint %d stalls at %.1f s for %.1f s", j.joint, j.at_s,
                  j.duration_s);
    add(buf);
  }
  for (std::size_t i = o.world.walkers.size(); i < f.world.walkers.size(); ++i) {
    const Walker& w = f.world.walkers[i];
    std::snprintf(buf, sizeof(buf), "a person crosses at (%.2f, %.2f) at %.1f m/s",
                  0.5 * (w.from_W.x() + w.to_W.x()), 0.5 * (w.from_W.y() + w.to_W.y()),
                  w.speed_mps);
    add(buf);
  }
  return out;
}

}  // namespace mmh::sim
