#include "mmh/mission/plan.hpp"

namespace mmh::mission {

const char* toString(StepKind k) {
  switch (k) {
    case StepKind::kNavigate:
      return "navigate";
    case StepKind::kDock:
      return "dock";
    case StepKind::kPick:
      return "pick";
    case StepKind::kPlace:
      return "place";
    case StepKind::kLeave:
      return "leave";
  }
  return "?";
}

std::vector<Step> planOf(const Task& task) {
  std::vector<Step> plan;
  if (!task.jobs.empty()) {
    for (std::size_t i = 0; i < task.jobs.size(); ++i) {
      const Job& j = task.jobs[i];
      if (i > 0) plan.push_back({StepKind::kLeave, task.jobs[i - 1].place_station});
      plan.push_back({StepKind::kNavigate, j.pick_station});
      plan.push_back({StepKind::kDock, j.pick_station});
      plan.push_back({StepKind::kPick, j.pick_station});
      plan.push_back({StepKind::kLeave, j.pick_station});
      plan.push_back({StepKind::kNavigate, j.place_station});
      plan.push_back({StepKind::kDock, j.place_station});
      plan.push_back({StepKind::kPlace, j.place_station});
    }
    return plan;
  }
  if (!task.start_docked) plan.push_back({StepKind::kNavigate, task.goal_station});
  if (task.dock && !task.start_docked) plan.push_back({StepKind::kDock, task.goal_station});
  if (task.pick) plan.push_back({StepKind::kPick, task.goal_station});
  return plan;
}

std::string describe(const std::vector<Step>& plan) {
  std::string s;
  for (const Step& st : plan) {
    s += (s.empty() ? "" : ", ") + std::string(toString(st.kind)) + "(" + st.station + ")";
  }
  return s;
}

}  // namespace mmh::mission
