#pragma once
// Helpers the robot loop's source files share (not installed).

#include <cstdio>
#include <string>

#include "mmh/navigation/marks.hpp"
#include "mmh/perception/landmarks.hpp"

namespace mmh::mission::detail {

/// printf-style text for a mode switch's cause (up to four numbers).
inline std::string format(const char* fmt, double a, double b = 0.0, double c = 0.0,
                          double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof(buf), fmt, a, b, c, d);
  return buf;
}

/// A perceived landmark as navigation's mark observation (in B).
inline navigation::MarkObservation toObservation(const perception::Landmark& lm) {
  navigation::MarkObservation o;
  o.type = lm.type == perception::LandmarkType::kRing ? navigation::MarkObservation::Type::kRing
                                                      : navigation::MarkObservation::Type::kStrip;
  o.p_BK = lm.p_BK;
  o.orientation_B_rad = lm.orientation_B_rad;
  o.outer_radius_m = lm.outer_radius_m;
  return o;
}

}  // namespace mmh::mission::detail
