#include "mmh/navigation/polar_histogram.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "mmh/common/geometry.hpp"

namespace mmh::navigation {

namespace {

double clearRadius(double cell_m, const PolarHistogramOptions& o) {
  return o.robot_radius_m + o.safety_m + 0.5 * std::sqrt(2.0) * cell_m;
}

/// How far along the unit direction u the disc of radius R reaches the point c (inf: never); 0
/// when the disc already overlaps c and u does not lead away from it.
double contactDistance(const Eigen::Vector2d& c, const Eigen::Vector2d& u, double R) {
  const double cu = c.dot(u), c2 = c.squaredNorm();
  if (c2 <= R * R) return cu >= 0.0 ? 0.0 : std::numeric_limits<double>::infinity();
  const double disc = cu * cu - c2 + R * R;
  if (disc < 0.0 || cu <= 0.0) return std::numeric_limits<double>::infinity();
  return cu - std::sqrt(disc);
}

double angleDistance(double a, double b) { return std::abs(wrapAngle(a - b)); }

}  // namespace

double sectorDirection(int k, int sectors) { return wrapAngle(2.0 * kPi * k / sectors); }

int sectorOf(double direction_rad, int sectors) {
  const double w = 2.0 * kPi / sectors;
  const int k = static_cast<int>(std::lround(wrapAngle(direction_rad) / w));
  return ((k % sectors) + sectors) % sectors;
}

std::vector<double> polarFreeDistance(const std::vector<Eigen::Vector2d>& cells_B, double cell_m,
                                      const PolarHistogramOptions& o) {
  const int n = o.sectors;
  std::vector<double> free(static_cast<std::size_t>(n), o.window_m);
  const double R = clearRadius(cell_m, o);
  const double w = 2.0 * kPi / n;
  std::vector<Eigen::Vector2d> u(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) u[static_cast<std::size_t>(k)] = {std::cos(w * k), std::sin(w * k)};
  for (const Eigen::Vector2d& c : cells_B) {
    const double d = c.norm();
    if (d > o.window_m + R) continue;
    // The directions whose swept disc can reach the cell lie within asin(R / d) of its bearing
    // (all of them when the disc overlaps it already); one sector more each side for rounding.
    int k0 = 0, k1 = n - 1;
    if (d > R) {
      const double bearing = std::atan2(c.y(), c.x()), half = std::asin(R / d);
      k0 = static_cast<int>(std::floor((bearing - half) / w)) - 1;
      k1 = static_cast<int>(std::ceil((bearing + half) / w)) + 1;
    }
    for (int k = k0; k <= k1; ++k) {
      const int s = ((k % n) + n) % n;
      const double t = contactDistance(c, u[static_cast<std::size_t>(s)], R);
      double& f = free[static_cast<std::size_t>(s)];
      f = std::min(f, t);
    }
  }
  return free;
}

std::vector<double> polarFreeDistanceBruteForce(const std::vector<uint8_t>& occupied, int width,
                                                int height, const Eigen::Vector2d& origin_B,
                                                double cell_m, const PolarHistogramOptions& o) {
  const int n = o.sectors;
  std::vector<double> free(static_cast<std::size_t>(n), o.window_m);
  const double R = clearRadius(cell_m, o);
  for (int k = 0; k < n; ++k) {
    const double a = 2.0 * kPi * k / n;
    const Eigen::Vector2d u(std::cos(a), std::sin(a));
    for (int j = 0; j < height; ++j) {
      for (int i = 0; i < width; ++i) {
        if (!occupied[static_cast<std::size_t>(j) * width + i]) continue;
        const Eigen::Vector2d c = origin_B + cell_m * Eigen::Vector2d(i + 0.5, j + 0.5);
        double& f = free[static_cast<std::size_t>(k)];
        f = std::min(f, contactDistance(c, u, R));
      }
    }
  }
  return free;
}

const std::vector<uint8_t>& SchmittHistogram::update(const std::vector<double>& free_m,
                                                     double tau_high_m, double tau_low_m) {
  if (open_.size() != free_m.size()) {
    const double tau = 0.5 * (tau_high_m + tau_low_m);
    open_.resize(free_m.size());
    for (std::size_t k = 0; k < free_m.size(); ++k) open_[k] = free_m[k] > tau;
    return open_;
  }
  for (std::size_t k = 0; k < free_m.size(); ++k) {
    if (free_m[k] > tau_high_m) {
      open_[k] = 1;
    } else if (free_m[k] < tau_low_m) {
      open_[k] = 0;
    }  // else: as it was (eq. 8's h_i = h_{i-1})
  }
  return open_;
}

SchmittThresholds schmittThresholds(double v_mps, double decel_mps2, double margin_m,
                                    double noise_band_m) {
  SchmittThresholds t;
  t.tau_m = v_mps * v_mps / (2.0 * decel_mps2) + margin_m;
  t.high_m = t.tau_m + 0.5 * noise_band_m;
  t.low_m = t.tau_m - 0.5 * noise_band_m;
  return t;
}

std::vector<OpenSector> openSectors(const std::vector<uint8_t>& open, int min_count) {
  const int n = static_cast<int>(open.size());
  std::vector<OpenSector> runs;
  if (n == 0) return runs;
  int start = -1;
  for (int k = 0; k < n; ++k) {
    if (!open[static_cast<std::size_t>(k)]) {
      start = k;
      break;
    }
  }
  if (start < 0) return {{0, n}};  // all open
  // Walk once around from a blocked sector, so that a run through sector 0 stays one run.
  int first = -1;
  for (int i = 1; i <= n; ++i) {
    const int k = (start + i) % n;
    const bool is_open = open[static_cast<std::size_t>(k)] != 0;
    if (is_open && first < 0) first = k;
    if (!is_open && first >= 0) {
      const int count = ((k - first) % n + n) % n;
      if (count >= min_count) runs.push_back({first, count});
      first = -1;
    }
  }
  return runs;
}

std::vector<double> rankDirections(const std::vector<OpenSector>& runs, int sectors,
                                   double target_rad, double heading_rad,
                                   std::optional<double> previous_rad,
                                   const SectorChoiceOptions& o) {
  std::vector<double> candidates;
  for (const OpenSector& r : runs) {
    const auto dirOf = [&](double k) { return wrapAngle(2.0 * kPi * k / sectors); };
    if (r.count < o.wide_count) {
      candidates.push_back(dirOf(r.first + 0.5 * (r.count - 1)));
      continue;
    }
    const int inset = o.wide_count / 2;
    candidates.push_back(dirOf(r.first + inset));
    candidates.push_back(dirOf(r.first + r.count - 1 - inset));
    // The target itself when it lies inside the run, away from its edges.
    const int kt = sectorOf(target_rad, sectors);
    const int offset = ((kt - r.first) % sectors + sectors) % sectors;
    if (r.count == sectors || (offset >= inset && offset <= r.count - 1 - inset)) {
      candidates.push_back(wrapAngle(target_rad));
    }
  }
  const auto cost = [&](double c) {
    return o.w_target * angleDistance(c, target_rad) + o.w_heading * angleDistance(c, heading_rad) +
           (previous_rad ? o.w_previous * angleDistance(c, *previous_rad) : 0.0);
  };
  std::stable_sort(candidates.begin(), candidates.end(),
                   [&](double a, double b) { return cost(a) < cost(b); });
  return candidates;
}

std::optional<double> chooseDirection(const std::vector<OpenSector>& runs, int sectors,
                                      double target_rad, double heading_rad,
                                      std::optional<double> previous_rad,
                                      const SectorChoiceOptions& o) {
  const auto ranked = rankDirections(runs, sectors, target_rad, heading_rad, previous_rad, o);
  if (ranked.empty()) return std::nullopt;
  return ranked.front();
}

}  // namespace mmh::navigation
