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

namespace {
/// The turns of every navigate step, each from where the robot is when it begins.
void addRoutes(const Task& task, const navigation::Site& site, std::vector<Step>* plan) {
  if (!site.hasGraph()) return;
  std::string from = task.start_before;
  for (Step& st : *plan) {
    if (st.kind != StepKind::kNavigate) continue;
    if (const auto r = site.route(from, st.station)) {
      st.turns = r->turns;
      st.merges = r->merges;
    }
    from = st.station;
  }
}

std::vector<Step> stepsOf(const Task& task) {
  std::vector<Step> plan;
  if (!task.jobs.empty()) {
    for (std::size_t i = 0; i < task.jobs.size(); ++i) {
      const Job& j = task.jobs[i];
      // A job that picks where the last one placed starts docked there: the pick at once.
      const bool here = i > 0 && task.jobs[i - 1].place_station == j.pick_station;
      if (i > 0 && !here) {
        plan.push_back(Step{StepKind::kLeave, task.jobs[i - 1].place_station, {}});
      }
      if (!here) {
        plan.push_back(Step{StepKind::kNavigate, j.pick_station, {}});
        plan.push_back(Step{StepKind::kDock, j.pick_station, {}});
      }
      plan.push_back(Step{StepKind::kPick, j.pick_station, {}});
      plan.push_back(Step{StepKind::kLeave, j.pick_station, {}});
      plan.push_back(Step{StepKind::kNavigate, j.place_station, {}});
      plan.push_back(Step{StepKind::kDock, j.place_station, {}});
      plan.push_back(Step{StepKind::kPlace, j.place_station, {}});
    }
    return plan;
  }
  if (!task.start_docked) plan.push_back(Step{StepKind::kNavigate, task.goal_station, {}});
  if (task.dock && !task.start_docked) plan.push_back(Step{StepKind::kDock, task.goal_station, {}});
  if (task.pick) plan.push_back(Step{StepKind::kPick, task.goal_station, {}});
  return plan;
}
}  // namespace

std::vector<Step> planOf(const Task& task, const navigation::Site& site) {
  std::vector<Step> plan = stepsOf(task);
  addRoutes(task, site, &plan);
  return plan;
}

TaskProblem validatePlan(const std::vector<Step>& plan, const RobotConfig& config) {
  if (plan.empty()) return {"plan", "has no steps"};
  bool docked = false, dock = false, manipulate = false;
  for (std::size_t i = 0; i < plan.size(); ++i) {
    const Step& st = plan[i];
    const std::string at = "step " + std::to_string(i) + " (" + toString(st.kind) + "): ";
    if (!config.site.find(st.station)) {
      return {"plan", at + "no station '" + st.station + "' in the site"};
    }
    for (const navigation::RouteTurn& t : st.turns) {
      const navigation::Station* j = config.site.findNode(t.junction);
      if (!j || j->kind != navigation::NodeKind::kJunction) {
        return {"plan", at + "'" + t.junction + "' is no junction of the site"};
      }
    }
    switch (st.kind) {
      case StepKind::kNavigate:
        docked = false;
        break;
      case StepKind::kDock:
        docked = dock = true;
        break;
      case StepKind::kPick:
      case StepKind::kPlace:
        if (!docked && i > 0)
          return {"plan", at + "the base is not docked at '" + st.station + "'"};
        manipulate = docked = true;
        break;
      case StepKind::kLeave:
        if (i + 1 == plan.size()) return {"plan", at + "a leave is never last"};
        if (i > 0 && !docked) return {"plan", at + "leaves no station it docked at"};
        docked = false;
        break;
    }
  }
  if (dock && !lookDownPoses(config))
    return {"plan", "the arm cannot look down at the docking mark"};
  if (manipulate && (!pickTopPose(config) || !placeTopPose(config) || !deckPoses(config))) {
    return {"plan", "the arm cannot reach the pick's, the place's or the deck's pose"};
  }
  return {};
}

std::string describe(const std::vector<Step>& plan) {
  std::string s;
  for (const Step& st : plan) {
    s += (s.empty() ? "" : ", ") + std::string(toString(st.kind)) + "(" + st.station;
    for (const navigation::RouteTurn& t : st.turns) {
      s += std::string(" via ") + t.junction + " " + navigation::toString(t.turn);
    }
    s += ")";
  }
  return s;
}

}  // namespace mmh::mission
