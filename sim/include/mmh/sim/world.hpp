#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "mmh/common/config.hpp"
#include "mmh/common/geometry.hpp"

namespace mmh::sim {

using Rgb = Eigen::Vector3d;  ///< 0..255 per channel

/// A flat mark painted on the floor (frame K: centre, x along the strip).
struct FloorMark {
  enum class Shape { kStrip, kRing } shape = Shape::kStrip;
  std::string name;
  Pose2 X_WK;
  double length_m = 0.40, width_m = 0.06;               ///< strip
  double outer_radius_m = 0.15, inner_radius_m = 0.08;  ///< ring
  Rgb color{235, 120, 30};
  bool docking = false;  ///< a station's docking mark (a rectangle drawn like a strip)
  /// Radius of a circle around the centre that holds the whole mark.
  double boundingRadius() const;
};

/// A solid on the floor: an upright box (frame at the bottom face's centre) or a vertical cylinder.
struct Solid {
  enum class Shape { kBox, kCylinder } shape = Shape::kBox;
  std::string name;
  Pose2 X_WS;
  Eigen::Vector3d size_m{0.5, 0.5, 0.8};  ///< box: x, y, z extents
  double radius_m = 0.2, height_m = 0.8;  ///< cylinder
  Rgb color{40, 70, 160};
  bool is_station = false;
  /// A station's dock (`dock: {pose, mark}`): the designated pose of B when docked (the ground
  /// truth the dock is scored against) and the docking mark's centre and long axis.
  bool has_dock = false;
  Pose2 X_WB_dock, X_WD;
};

/// The workpiece to pick (§IV): a rectangular parallelepiped lying on a station's top, with a full
/// 3D pose (frame P at the centre of its bottom face, z_P up through its top face; x_P along its
/// length). Its top face has a colour of its own (what the servo's features are taken from).
struct Workpiece {
  std::string name = "workpiece";
  Eigen::Isometry3d X_WP = Eigen::Isometry3d::Identity();
  Eigen::Vector3d size_m{0.06, 0.04, 0.04};  ///< length, width, height
  Rgb color{150, 150, 160};                  ///< sides
  Rgb top_color{40, 80, 200};                ///< top face
  /// The designated grasp: the gripper's tool point this far below the top face's centre, its z
  /// down the face's normal, closing along the length (the fingers parallel to the short sides).
  double grasp_depth_m = 0.02;
  /// The top face's centre, and the face in W.
  Eigen::Isometry3d X_WTop() const {
    Eigen::Isometry3d X = X_WP;
    X.translate(Eigen::Vector3d(0, 0, size_m.z()));
    return X;
  }
  /// The designated grasp pose of the gripper's tool point G in W.
  Eigen::Isometry3d X_WGrasp() const {
    Eigen::Isometry3d X = X_WTop();
    X.translate(Eigen::Vector3d(0, 0, -grasp_depth_m));
    X.rotate(Eigen::AngleAxisd(3.14159265358979323846, Eigen::Vector3d::UnitX()));
    return X;
  }
};

/// A station's place fixture: a flat plate of its own colour on the station's top, larger than the
/// workpiece (its outline stays in view around a held workpiece). The workpiece is placed resting
/// on the plate's top, centred and along the plate's x (the designated place pose).
struct PlaceFixture {
  std::string name;
  std::string station;
  Workpiece plate;  ///< drawn as a box: X_WP at its bottom face's centre, size, colour
  /// The designated pose of a placed workpiece's frame P (bottom face centre): the plate's top.
  Eigen::Isometry3d X_WPlace() const { return plate.X_WTop(); }
};

struct Floor {
  Rgb color{128, 128, 124};
  double texture_amplitude = 10.0;  ///< +- grey levels of the static floor texture
  double texture_cell_m = 0.02;
  /// The floor ahead slopes: the plane through the point below the robot is rotated by these
  /// angles about x_W and y_W (rad; a real hall: up to 1 deg), while the robot stays level.
  double tilt_x_rad = 0.0, tilt_y_rad = 0.0;
  /// A glossy floor (epoxy, as in fabs) mirrors the hall's ceiling lights: Blinn-Phong highlights
  /// added in white to the floor and its marks, `glare` grey levels (before the exposure's gain)
  /// at a highlight's centre, falling off as cos(angle to the half-vector)^glare_shininess. The
  /// lights hang in a square grid `light_spacing_m` apart at `light_height_m`, one above
  /// `light_origin_xy_m`. 0: a matte floor.
  double glare = 0.0;
  double glare_shininess = 300.0;
  double light_spacing_m = 3.0, light_height_m = 4.5;
  Eigen::Vector2d light_origin_xy_m{0.0, 0.0};
};

/// A patch of dirt on the floor (a disc drawn over the marks).
struct Dirt {
  Eigen::Vector2d p_W{0, 0};
  double radius_m = 0.05;
  Rgb color{95, 88, 80};
};

/// The hall's light changes to `illumination` at time `at_s` (a door opens, a lamp fails).
struct LightStep {
  double at_s = 0.0;
  double illumination = 1.0;
};

/// A person walking across the hall (a moving obstacle the map has never seen): an upright
/// cylinder walking a straight line from `from_W` to `to_W` at `speed_mps`, where it stands
/// still. It sets off at `start_s`, or, with a trigger, when the robot's true base first comes
/// within `trigger_radius_m` of `trigger_W` (a person who steps out as the robot comes by).
struct Walker {
  std::string name = "walker";
  Eigen::Vector2d from_W{0, 0}, to_W{0, 0};
  double speed_mps = 1.2;
  double start_s = 0.0;
  std::optional<Eigen::Vector2d> trigger_W;
  double trigger_radius_m = 2.0;
  double radius_m = 0.25, height_m = 1.75;
  Rgb color{45, 55, 90};  ///< workwear navy
  /// Where the walker is `walked_s` seconds after setting off.
  Eigen::Vector2d at(double walked_s) const;
};

/// The curve a scenario's marks were laid along (`world.path`): lines and circular arcs from a
/// start pose, sampled about every 5 mm. The ground truth paths are graded against.
struct DesignatedPath {
  std::vector<Pose2> samples;  ///< position and tangent
  std::vector<double> s_m;     ///< each sample's arc length
  double sample_m = 0.005;
  bool empty() const { return samples.empty(); }
  double length() const { return s_m.empty() ? 0.0 : s_m.back(); }
  /// Pose on the path at arc length s (clamped to the path).
  Pose2 at(double s_m) const;
};

struct World {
  Floor floor;
  DesignatedPath path;  ///< empty unless the world states one
  /// Mark paths that branch off the designated one at junctions (`world.branches`, each like
  /// `path` with its strips): drawn on the floor, not the way the run is graded along.
  std::vector<DesignatedPath> branches;
  std::vector<FloorMark> marks;
  std::vector<Solid> solids;  ///< obstacles and stations
  std::vector<Workpiece> workpieces;
  std::vector<PlaceFixture> fixtures;
  Rgb wall_color{200, 200, 205};
  std::vector<Dirt> dirt;
  /// Scales the light from every surface (1: as configured; 0.5: a dim hall; 1.3: bright light).
  double illumination = 1.0;
  /// How worn the path's strips and rings are (0: new tape; `mark_wear`): the share of each
  /// mark's area scuffed through to the floor, and half of it the share its colour has faded
  /// towards the floor's. The scuffs are drawn per run (wornMarks).
  double mark_wear = 0.0;
  std::vector<LightStep> light_steps;  ///< in time order
  std::vector<Walker> walkers;  ///< people crossing (the simulator moves them; not in `solids`)
  /// Boxes that ride on the robot's base (the deck's check plate): drawn, not solids of the
  /// ground truth's check; the simulator moves them with the base.
  std::vector<Workpiece> on_base;

  const FloorMark* findMark(const std::string& name) const;
  /// The station named so; nullptr when none is.
  const Solid* findStation(const std::string& name) const;
  /// The place fixture on the named station; nullptr when it has none.
  const PlaceFixture* findFixture(const std::string& station) const;
  /// The illumination at time t_s (after the light steps so far).
  double illuminationAt(double t_s) const;
};

/// The world with its marks worn as `mark_wear` says: each strip and ring (not the stations'
/// docking marks, kept clean at the station) faded towards the floor's colour by mark_wear / 2
/// and scuffed through to the floor (dirt discs of the floor's colour, 4-10 mm in radius,
/// centred inside the mark) until the discs' areas add up to mark_wear of the mark's. Drawn
/// from `seed`; the world as it is when mark_wear is 0.
World wornMarks(World world, uint64_t seed);

/// Reads `floor` (with `tilt_deg: [about x, about y]`), `marks` (type strip|ring), `obstacles`
/// (type box|cylinder), `stations` (boxes), `dirt`, `wall_color_rgb`, `illumination`, `mark_wear`,
/// `light_steps`, `walkers` (each `{name, from, to, speed_mps, start_s | trigger: {xy,
/// radius_m}, radius_m, height_m, color_rgb}`), and `path`: ... A station may have `dock: {pose:
/// {xy, yaw_deg}, mark: {xy, yaw_deg}}`: its docking mark is drawn from `MarkDefaults` docking
/// size. `workpieces`: each
/// `{name, xyz, rpy_deg, size_m, color_rgb, top_color_rgb}` (the bottom face's centre).
/// `fixtures`: each `{name, station, xyz, yaw_deg, size_m, color_rgb}` (the plate's bottom face's
/// centre on the station's top). `path`:
/// `start {xy, yaw_deg}`, `segments` (each `{line_m}`, `{arc_deg, radius_m}` or `{kink_deg}`,
/// positive angles turn left), `strips {from_m, spacing_m, to_m}` laid along it, `ring {name, at_m,
/// outer_radius_m}` and `station {name, at_m, size_m}` on it. `branches`: further paths (each
/// `start`, `segments`, `strips`) the marks branch into at junctions. Strips and rings whose size
/// the world file leaves out take these (the site's mark geometry).
struct MarkDefaults {
  double strip_length_m = 0.30, strip_width_m = 0.05;
  double ring_inner_ratio = 0.5;  ///< inner radius / outer radius
  double docking_mark_length_m = 0.16, docking_mark_width_m = 0.10;
};
World loadWorld(const ConfigNode& node, const MarkDefaults& defaults = {});

}  // namespace mmh::sim
