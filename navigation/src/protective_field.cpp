#include "mmh/navigation/protective_field.hpp"

#include <algorithm>
#include <cmath>

namespace mmh::navigation {

ProtectiveFieldOptions loadProtectiveFieldOptions(const ConfigNode& node) {
  ProtectiveFieldOptions o;
  o.enabled = node.boolean("enabled");
  o.brake_decel_mps2 = node.number("brake_decel_mps2", 0.05, 10.0);
  o.reaction_s = node.number("reaction_s", 0.0, 2.0);
  o.margin_m = node.number("margin_m", 0.0, 1.0);
  o.side_margin_m = node.number("side_margin_m", 0.0, 0.5);
  o.min_feet = node.integer("min_feet", 1, 640);
  o.clear_s = node.number("clear_s", 0.0, 10.0);
  o.blocked_after_s = node.number("blocked_after_s", 0.5, 600.0);
  if (o.blocked_after_s <= o.clear_s) {
    node.fail("blocked_after_s", "must be longer than clear_s");
  }
  if (node.has("back_ups")) o.back_ups = node.integer("back_ups", 0, 10);
  if (node.has("back_up_after_s")) o.back_up_after_s = node.number("back_up_after_s", 0.5, 600.0);
  if (node.has("back_up_m")) o.back_up_m = node.number("back_up_m", 0.05, 3.0);
  if (node.has("cut_explain_m")) o.cut_explain_m = node.number("cut_explain_m", 0.0, 1.0);
  if (node.has("static_after_s")) o.static_after_s = node.number("static_after_s", 0.0, 60.0);
  if (o.back_ups > 0 && o.back_up_after_s >= o.blocked_after_s) {
    node.fail("back_up_after_s", "must be shorter than blocked_after_s");
  }
  return o;
}

ProtectiveField::ProtectiveField(const ProtectiveFieldOptions& options,
                                 const mapping::Footprint& outline)
    : o_(options),
      x_back_(outline.center_x_m - 0.5 * outline.length_m),
      x_front_(outline.center_x_m + 0.5 * outline.length_m),
      half_width_(0.5 * outline.width_m + options.side_margin_m) {}

double ProtectiveField::reachM(double v_mps) const {
  const double v = std::max(0.0, v_mps);
  return v * o_.reaction_s + v * v / (2.0 * o_.brake_decel_mps2) + o_.margin_m;
}

bool ProtectiveField::inField(const Eigen::Vector2d& p, double kappa, double reach) const {
  const bool under_now = p.x() >= x_back_ && p.x() <= x_front_ && std::abs(p.y()) <= half_width_;
  if (under_now) return false;  // a foot seen under the outline is a misprojection, not ahead
  // The outline at poses along the arc every 2 cm up to the reach; a foot is in the field when
  // one of them holds it ahead of where the outline stands now.
  constexpr double kStepM = 0.02;
  const int n = static_cast<int>(std::ceil(reach / kStepM));
  for (int i = 1; i <= n; ++i) {
    const double s = std::min(reach, i * kStepM);
    // The pose after arc length s: heading kappa s, position on the circle (or the line).
    const double th = kappa * s;
    const double x = std::abs(kappa) < 1e-9 ? s : std::sin(th) / kappa;
    const double y = std::abs(kappa) < 1e-9 ? 0.0 : (1.0 - std::cos(th)) / kappa;
    const double c = std::cos(th), sn = std::sin(th);
    const double dx = p.x() - x, dy = p.y() - y;
    const double u = c * dx + sn * dy, w = -sn * dx + c * dy;
    if (u >= x_back_ && u <= x_front_ && std::abs(w) <= half_width_) return true;
  }
  return false;
}

std::optional<Eigen::Vector2d> ProtectiveField::intrusion(
    const std::vector<Eigen::Vector2d>& feet_B, double v_mps, double omega_radps) const {
  std::vector<FootSpan> spans;
  spans.reserve(feet_B.size());
  for (const Eigen::Vector2d& p : feet_B) spans.push_back({p, p, std::nullopt});
  return intrusion(spans, v_mps, omega_radps);
}

std::optional<Eigen::Vector2d> ProtectiveField::intrusion(const std::vector<FootSpan>& spans_B,
                                                          double v_mps, double omega_radps) const {
  if (!o_.enabled || v_mps <= 0.0) return std::nullopt;
  const double reach = reachM(v_mps);
  const double kappa = omega_radps / v_mps;  // the arc's curvature, left positive
  constexpr double kSpanStepM = 0.02;
  int inside = 0;
  std::optional<Eigen::Vector2d> nearest;
  for (const FootSpan& f : spans_B) {
    const double len = (f.b_B - f.a_B).norm();
    const int n = static_cast<int>(std::ceil(len / kSpanStepM));
    std::optional<Eigen::Vector2d> hit;
    if (f.ahead_B && inField(*f.ahead_B, kappa, reach)) hit = *f.ahead_B;
    for (int i = 0; i <= n; ++i) {
      const Eigen::Vector2d p = n == 0 ? f.a_B : f.a_B + (f.b_B - f.a_B) * (double(i) / n);
      if (inField(p, kappa, reach) && (!hit || p.x() < hit->x())) hit = p;
    }
    if (!hit) continue;
    ++inside;
    if (!nearest || hit->x() < nearest->x()) nearest = hit;
  }
  if (inside < o_.min_feet) return std::nullopt;
  return nearest;
}

FootSpan movedSpan(const FootSpan& f, const Pose2& X_B2B1) {
  FootSpan out{X_B2B1.apply(f.a_B), X_B2B1.apply(f.b_B), std::nullopt};
  if (f.ahead_B) out.ahead_B = X_B2B1.apply(*f.ahead_B);
  return out;
}

FootSpan cutColumnSpan(const Eigen::Vector2d& p_B_near, const Eigen::Vector2d& p_B_camera,
                       const std::vector<Eigen::Vector2d>& mapped_B, double explain_m) {
  // Cut off by the image's bottom, the obstacle stands somewhere on the column's line of sight
  // over the floor before the view's near edge, from there back to the camera. Walking back from
  // the near edge, the first point within explain_m of a mapped cell is where the obstacle the
  // column shows stands (one passed beside, seen whole before): the span ends there. Else it may
  // stand anywhere on it (a person stepping in from the side of the view, never mapped).
  const Eigen::Vector2d d = p_B_camera - p_B_near;
  const double dd = d.squaredNorm();
  if (dd < 1e-12) return {p_B_near, p_B_near, std::nullopt};
  double t_end = 1.0;  // the span's end as a fraction of the way to the camera
  std::optional<Eigen::Vector2d> explained_by;
  for (const Eigen::Vector2d& m : mapped_B) {
    const double t = (m - p_B_near).dot(d) / dd;  // the cell's projection on the line of sight
    const double off2 = (p_B_near + t * d - m).squaredNorm();
    if (off2 > explain_m * explain_m) continue;
    // The first point of the line within explain_m of the cell, within the span.
    const double half = std::sqrt((explain_m * explain_m - off2) / dd);
    const double t_in = t - half;
    if (t_in <= 1.0 && t + half >= 0.0 && std::max(0.0, t_in) < t_end) {
      t_end = std::max(0.0, t_in);
      explained_by = m;
    }
  }
  return {p_B_near, p_B_near + t_end * d, explained_by};
}

}  // namespace mmh::navigation
