#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace mmh::navigation {

/// The polar obstacle histogram (POH, §III.D) around the base origin.
struct PolarHistogramOptions {
  int sectors = 72;       ///< over 360 deg, sector k centred on k * 360 / sectors
  double window_m = 3.0;  ///< obstacles farther are not counted; a free sector's value
  /// The robot as a disc swept along the sector: half its width in the loop (its lane when it
  /// drives along the sector, the paper's erosion by half the width; the turn onto the sector is
  /// the FCL check's business), the circumscribed radius about B for a robot that turns in place.
  double robot_radius_m = 0.5;
  double safety_m = 0.05;  ///< kept clear of every obstacle on top of the radius
};

/// Free distance per sector: how far the base origin can travel straight along the sector's
/// centre direction before the robot, as a disc of robot_radius + safety (+ half a cell's diagonal,
/// as cells stand for squares), touches an occupied cell; window_m when nothing is in the way.
/// This is the enlargement done exactly: the swept disc against each cell, rather than the
/// paper's erosion of the image histogram by half the width or VFH+'s angular widening
/// asin((r + d_s) / d) with the cell's own distance as magnitude (both approximate the distance to
/// contact that the stopping threshold is compared with). 0 in every direction whose first metre
/// already overlaps a cell (the robot is in contact there).
/// `cells_B`: occupied cell centres in the base frame B, `cell_m` their size.
std::vector<double> polarFreeDistance(const std::vector<Eigen::Vector2d>& cells_B, double cell_m,
                                      const PolarHistogramOptions& o);

/// The same by brute force, every sector against every cell of a grid (rows of `occupied` flags,
/// cell (0, 0) centred at origin_B + half a cell): the reference the fast version is tested and
/// benchmarked against.
std::vector<double> polarFreeDistanceBruteForce(const std::vector<uint8_t>& occupied, int width,
                                                int height, const Eigen::Vector2d& origin_B,
                                                double cell_m, const PolarHistogramOptions& o);

/// Eq. (8): the binary POH with the Schmitt trigger. A sector opens only when its free distance
/// exceeds tau_high and blocks only when it falls below tau_low; between them it keeps its state
/// from the previous update (h_{i-1} read as the same sector one update earlier: a temporal
/// hysteresis, which is what stops a narrow opening from flickering).
class SchmittHistogram {
 public:
  /// First update: sectors take tau (the band's middle) as a single threshold.
  const std::vector<uint8_t>& update(const std::vector<double>& free_m, double tau_high_m,
                                     double tau_low_m);
  const std::vector<uint8_t>& open() const { return open_; }
  void reset() { open_.clear(); }

 private:
  std::vector<uint8_t> open_;
};

/// tau from the speed: the stopping distance v^2 / (2 a) plus a margin; tau_high and tau_low are
/// tau +- half the noise-rejection band.
struct SchmittThresholds {
  double tau_m = 0.0, high_m = 0.0, low_m = 0.0;
};
SchmittThresholds schmittThresholds(double v_mps, double decel_mps2, double margin_m,
                                    double noise_band_m);

/// A run of open sectors (circular: it may wrap through sector 0).
struct OpenSector {
  int first = 0;  ///< first sector of the run (counter-clockwise)
  int count = 0;  ///< sectors in the run
};
/// Every run of open sectors of at least `min_count`.
std::vector<OpenSector> openSectors(const std::vector<uint8_t>& open, int min_count = 1);

/// Sector choice (VFH+): candidate directions are a narrow run's centre, and a wide run's two
/// edges moved `wide_count / 2` sectors inwards plus the target direction when it lies inside; the
/// chosen one minimises w_target |c - target| + w_heading |c - heading| + w_previous |c -
/// previous| (VFH+'s 5 / 2 / 2). Directions in rad in the base frame; nullopt when nothing is open.
struct SectorChoiceOptions {
  int wide_count = 8;  ///< a run this long or longer is wide
  double w_target = 5.0, w_heading = 2.0, w_previous = 2.0;
};
/// Every candidate direction, cheapest first (chooseDirection is the first).
std::vector<double> rankDirections(const std::vector<OpenSector>& runs, int sectors,
                                   double target_rad, double heading_rad,
                                   std::optional<double> previous_rad,
                                   const SectorChoiceOptions& o = {});
std::optional<double> chooseDirection(const std::vector<OpenSector>& runs, int sectors,
                                      double target_rad, double heading_rad,
                                      std::optional<double> previous_rad,
                                      const SectorChoiceOptions& o = {});

/// The centre direction of sector k (rad, in (-pi, pi]).
double sectorDirection(int k, int sectors);
/// The sector holding a direction.
int sectorOf(double direction_rad, int sectors);

}  // namespace mmh::navigation
