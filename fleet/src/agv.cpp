#include "mmh/fleet/agv.hpp"

#include <cmath>

namespace mmh::fleet {

namespace {
constexpr double kSettleS = 0.5;  ///< a cancelled drive: the base brought to rest
// The simulated battery: a charge that falls with the robot's time and the distance driven.
constexpr double kBatteryPerS = 0.002, kBatteryPerM = 0.05;  // % per s, % per m

bool success(mission::Mode m) {
  return m == mission::Mode::kArrived || m == mission::Mode::kDocked ||
         m == mission::Mode::kGrasped || m == mission::Mode::kCompleted;
}

int topicIndex(const std::string& topic) {
  const auto& t = vdaTopics();
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (t[i] == topic) return static_cast<int>(i);
  }
  return 7;
}
}  // namespace

Agv::Agv(AgvRobot robot, OrderBook book, AgvIdentity id, MessageValidator validator,
         Publish publish)
    : robot_(std::move(robot)),
      book_(std::move(book)),
      id_(std::move(id)),
      validator_(std::move(validator)),
      publish_(std::move(publish)) {}

Json Agv::header(const std::string& topic) const {
  return {{"headerId", header_ids_[topicIndex(topic)]++},
          {"timestamp", isoTimestamp()},
          {"version", kVdaVersion},
          {"manufacturer", id_.manufacturer},
          {"serialNumber", id_.serial}};
}

Json Agv::connection(const std::string& state) const {
  Json m = header("connection");
  m["connectionState"] = state;
  return m;
}

void Agv::reject(const std::vector<VdaError>& errors) {
  errors_.insert(errors_.end(), errors.begin(), errors.end());
  constexpr std::size_t kMaxErrors = 64;  // the oldest go first
  if (errors_.size() > kMaxErrors) {
    errors_.erase(errors_.begin(), errors_.end() - static_cast<std::ptrdiff_t>(kMaxErrors));
  }
  publishState();
}

void Agv::receive(const std::string& topic, const std::string& payload) {
  Json msg;
  try {
    msg = Json::parse(payload);
  } catch (const std::exception& e) {
    return reject({{"validationError", {{"topic", topic}}, "not JSON: " + std::string(e.what())}});
  }
  if (const std::string why = validator_.check(topic, msg); !why.empty()) {
    std::vector<std::pair<std::string, std::string>> refs = {{"topic", topic}};
    if (msg.is_object() && msg.contains("headerId"))
      refs.push_back({"headerId", msg["headerId"].dump()});
    return reject({{"validationError", refs, why}});
  }
  if (msg.at("manufacturer") != id_.manufacturer || msg.at("serialNumber") != id_.serial) {
    return reject({{"validationError",
                    {{"topic", topic}, {"headerId", msg["headerId"].dump()}},
                    "addressed to " + msg.at("manufacturer").get<std::string>() + "/" +
                        msg.at("serialNumber").get<std::string>() + ", not to this robot"}});
  }
  if (topic == "order") return onOrder(msg);
  for (const Json& a : msg.at("actions")) onInstantAction(a);
  publishState();
}

void Agv::onOrder(const Json& msg) {
  if (cancel_pending_) {
    return reject({{"orderError",
                    {{"orderId", msg.at("orderId")}},
                    "a cancelOrder is being carried out: the order comes too early"}});
  }
  OrderBook::Decision d = book_.receive(msg);
  switch (d.kind) {
    case OrderBook::Decision::Kind::kRejected:
      return reject(d.errors);
    case OrderBook::Decision::Kind::kIgnored:
      return;
    case OrderBook::Decision::Kind::kNewOrder:
    case OrderBook::Decision::Kind::kUpdate: {
      const bool update = d.kind == OrderBook::Decision::Kind::kUpdate;
      errors_.clear();
      if (report_.is_null()) {
        // A new order, or an update of one that had ended (its report written): a report anew.
        report_ = {{"orderId", book_.orderId()},
                   {"received", isoTimestamp()},
                   {"robot_time_start_s", robot_time_s_},
                   {"updates", Json::array()}};
      }
      report_["updates"].push_back(msg.at("orderUpdateId"));
      run(std::move(d.steps), update && loop_ && !loop_->finished());
      // Nothing to drive or do (the order names only where the robot stands): ended at once.
      if (!book_.active()) endOrder("finished");
      break;
    }
  }
  state_dirty_ = true;
  publishState();
}

void Agv::run(std::vector<OrderStep> steps, bool append) {
  if (steps.empty()) return;
  std::vector<mission::Step> plan;
  for (const OrderStep& s : steps) plan.push_back(s.step);
  if (append) {
    if (const mission::TaskProblem e = loop_->appendSteps(plan)) {
      errors_.push_back({"orderUpdateError", {{"orderId", book_.orderId()}}, e.message, true});
      book_.fail();
      return;
    }
    tags_.insert(tags_.end(), steps.begin(), steps.end());
    return;
  }
  try {
    loop_ = std::make_unique<mission::RobotLoop>(*robot_.config, plan, *robot_.camera, *robot_.base,
                                                 *robot_.arm, robot_.arm_pose);
  } catch (const std::exception& e) {
    errors_.push_back({"orderError", {{"orderId", book_.orderId()}}, e.what(), true});
    book_.fail();
    loop_.reset();
    return;
  }
  loop_->setGripper(robot_.gripper);
  if (robot_.commission) robot_.commission(*loop_);
  tags_ = std::move(steps);
  tracked_ = entered_ = 0;
}

void Agv::onInstantAction(const Json& a) {
  const std::string id = a.at("actionId"), type = a.at("actionType");
  using S = ActionStatus;
  if (type == "startPause" || type == "stopPause") {
    paused_ = type == "startPause";
    if (paused_) {
      robot_.base->command(0.0, 0.0);
      v_mps_ = omega_radps_ = 0.0;
    }
    return book_.addInstantAction(id, type, S::kFinished);
  }
  if (type == "stateRequest") return book_.addInstantAction(id, type, S::kFinished);
  if (type == "factsheetRequest") {
    publishFactsheet();
    return book_.addInstantAction(id, type, S::kFinished);
  }
  if (type == "initPosition") {
    double x = 0, y = 0, theta = 0;
    std::string map;
    for (const Json& p : a.value("actionParameters", Json::array())) {
      const std::string k = p.at("key");
      const Json& v = p.at("value");
      if (k == "x" && v.is_number()) x = v;
      if (k == "y" && v.is_number()) y = v;
      if (k == "theta" && v.is_number()) theta = v;
      if (k == "mapId" && v.is_string()) map = v;
    }
    if (!map.empty() && map != book_.site().map_id) {
      errors_.push_back(
          {"validationError",
           {{"actionId", id}},
           "initPosition on map '" + map + "', not the site's '" + book_.site().map_id + "'"});
      return book_.addInstantAction(id, type, S::kFailed, "unknown mapId");
    }
    const Pose2 X_MB{x, y, theta};
    X_MO_ = X_MB * robot_.base->odometry().X_OB.inverse();
    return book_.addInstantAction(id, type, S::kFinished);
  }
  if (type == "cancelOrder") {
    if (!book_.active() && !book_.failed()) {
      errors_.push_back({"noOrderToCancel", {{"actionId", id}}, "no order runs"});
      return book_.addInstantAction(id, type, S::kFailed, "no order to cancel");
    }
    book_.addInstantAction(id, type, S::kRunning);
    cancel_pending_ = id;
    const bool manipulating = loop_ && !loop_->finished() && entered_ > 0 &&
                              entered_ - 1 < tags_.size() && !tags_[entered_ - 1].action_id.empty();
    if (!manipulating) finishCancel();  // else at the running action's end (track)
    return;
  }
  errors_.push_back({"unsupportedActionError",
                     {{"actionId", id}, {"actionType", type}},
                     "instant action '" + type +
                         "' is not supported (startPause, stopPause, cancelOrder, stateRequest, "
                         "factsheetRequest, initPosition)"});
  book_.addInstantAction(id, type, S::kFailed, "not supported");
}

void Agv::finishCancel() {
  // The robot stops where it is: a drive is brought to rest, a running pick or drop has ended.
  const bool driving = loop_ && !loop_->finished() &&
                       loop_->step().kind != mission::StepKind::kLeave &&
                       loop_->step().kind != mission::StepKind::kPick &&
                       loop_->step().kind != mission::StepKind::kPlace;
  const bool docked = book_.docked() && !(loop_ && !loop_->finished() &&
                                          loop_->step().kind == mission::StepKind::kNavigate);
  robot_.base->command(0.0, 0.0);
  if (driving) robot_.clock->wait(kSettleS);
  v_mps_ = omega_radps_ = 0.0;
  const std::string ahead = docked ? "" : book_.nextReleasedNode();
  book_.cancel(ahead, docked);
  book_.setActionStatus(*cancel_pending_, ActionStatus::kFinished);
  cancel_pending_.reset();
  loop_.reset();
  tags_.clear();
  endOrder("cancelled");
}

void Agv::track() {
  const std::size_t now = loop_->stepIndex();
  const bool done = loop_->finished() && success(loop_->mode());
  const std::size_t ended = done ? tags_.size() : std::min(now, tags_.size());
  // Via nodes passed on the way: the robot's centre past their ring.
  if (!loop_->finished() && now < tags_.size() &&
      tags_[now].step.kind == mission::StepKind::kNavigate && last_X_OB_) {
    for (const navigation::RingTrack& r : loop_->approach().rings()) {
      for (const uint32_t seq : tags_[now].via_sequence_ids) {
        if (!book_.pending(seq, r.station)) continue;
        if (last_X_OB_->inverse().apply(r.p_OK).x() < 0.0) {
          book_.nodeReached(seq);
          distance_since_node_m_ = 0.0;
          state_dirty_ = true;
        }
      }
    }
  }
  for (; tracked_ < ended; ++tracked_) {
    const OrderStep& t = tags_[tracked_];
    for (const uint32_t seq : t.via_sequence_ids) book_.nodeReached(seq);
    if (t.node_sequence_id) {
      book_.nodeReached(*t.node_sequence_id);
      distance_since_node_m_ = 0.0;
    }
    const bool action_ends = !t.action_id.empty() && t.step.kind != mission::StepKind::kDock;
    if (action_ends) book_.setActionStatus(t.action_id, ActionStatus::kFinished);
    state_dirty_ = true;
    if (action_ends && cancel_pending_) return finishCancel();
  }
  for (; entered_ <= std::min(now, tags_.size() - 1) && !done; ++entered_) {
    const OrderStep& t = tags_[entered_];
    if (t.action_id.empty()) continue;
    book_.setActionStatus(t.action_id, t.step.kind == mission::StepKind::kDock
                                           ? ActionStatus::kInitializing
                                           : ActionStatus::kRunning);
    state_dirty_ = true;
  }
  if (loop_->finished() && !success(loop_->mode())) {
    const std::string mode = mission::toString(mission::outcomeOf(loop_->mode()));
    const std::string cause =
        loop_->modeSwitches().empty() ? mode : loop_->modeSwitches().back().cause;
    if (now < tags_.size() && !tags_[now].action_id.empty()) {
      book_.setActionStatus(tags_[now].action_id, ActionStatus::kFailed, mode + ": " + cause);
    }
    errors_.push_back({"missionFailed", {{"orderId", book_.orderId()}}, mode + ": " + cause, true});
    book_.fail();
    state_dirty_ = true;
    if (cancel_pending_) return finishCancel();
    endOrder(mode);
  }
}

void Agv::endOrder(const std::string& outcome) {
  if (report_.is_null()) return;
  report_["outcome"] = outcome;
  report_["ended"] = isoTimestamp();
  report_["robot_time_end_s"] = robot_time_s_;
  report_["lastNodeId"] = book_.lastNodeId();
  Json s;
  book_.fillState(&s);
  report_["actionStates"] = s["actionStates"];
  report_["errors"] = Json::array();
  for (const VdaError& e : errors_) report_["errors"].push_back(e.toJson());
  if (on_order_end) on_order_end(&report_);
  report_ = Json();
  state_dirty_ = true;
}

bool Agv::step(double now_s) {
  bool worked = false;
  if (!paused_ && loop_ && !loop_->finished()) {
    const mission::CycleReport& c = loop_->cycle();
    if (last_X_OB_) {
      const double d = std::hypot(c.X_OB.x - last_X_OB_->x, c.X_OB.y - last_X_OB_->y);
      odometer_m_ += d;
      distance_since_node_m_ += d;
    }
    last_X_OB_ = c.X_OB;
    v_mps_ = c.v_mps;
    omega_radps_ = c.omega_radps;
    const double period = 1.0 / robot_.config->camera.frame_rate_hz;
    track();
    if (loop_ && !loop_->finished()) {
      robot_.clock->wait(period);
      robot_time_s_ += period;
    } else {
      v_mps_ = omega_radps_ = 0.0;
    }
    worked = true;
  }
  const bool active = book_.active();
  if (order_was_active_ && !active && !report_.is_null() && !book_.failed()) endOrder("finished");
  order_was_active_ = active;
  if (state_dirty_ || changeKey() != last_key_ || now_s - last_state_s_ >= state_every_s) {
    publishState();
    last_state_s_ = now_s;
  }
  if (now_s - last_vis_s_ >= visualization_every_s) {
    publish_("visualization", visualization(), 0, false);
    last_vis_s_ = now_s;
  }
  return worked;
}

Agv::ChangeKey Agv::changeKey() const {
  return {book_.revision(), std::abs(v_mps_) > 1e-4 || std::abs(omega_radps_) > 1e-4, paused_,
          errors_.size()};
}

Json Agv::visualization() const {
  Json m = header("visualization");
  const Pose2 X_OB = robot_.base->odometry().X_OB;
  const Pose2 X = X_MO_ ? *X_MO_ * X_OB : X_OB;
  m["agvPosition"] = {{"x", X.x},
                      {"y", X.y},
                      {"theta", std::remainder(X.yaw, 2.0 * M_PI)},
                      {"mapId", book_.site().map_id},
                      {"positionInitialized", X_MO_.has_value()}};
  m["velocity"] = {{"vx", v_mps_}, {"vy", 0.0}, {"omega", omega_radps_}};
  return m;
}

Json Agv::state() const {
  Json m = header("state");
  book_.fillState(&m);
  const Json vis = visualization();
  m["agvPosition"] = vis["agvPosition"];
  m["velocity"] = vis["velocity"];
  m["driving"] = std::abs(v_mps_) > 1e-4 || std::abs(omega_radps_) > 1e-4;
  m["paused"] = paused_;
  m["newBaseRequest"] = false;
  m["distanceSinceLastNode"] = distance_since_node_m_;
  m["operatingMode"] = "AUTOMATIC";
  m["loads"] = Json::array();
  if (book_.loaded()) {
    m["loads"].push_back(
        {{"loadId", "workpiece"}, {"loadType", "workpiece"}, {"loadPosition", "deck"}});
  }
  const double charge =
      std::max(0.0, 100.0 - kBatteryPerS * robot_time_s_ - kBatteryPerM * odometer_m_);
  m["batteryState"] = {
      {"batteryCharge", charge}, {"charging", false}, {"reach", charge / kBatteryPerM}};
  m["errors"] = Json::array();
  for (const VdaError& e : errors_) m["errors"].push_back(e.toJson());
  m["information"] = Json::array();
  if (loop_) {
    m["information"].push_back({{"infoType", "mode"},
                                {"infoLevel", "INFO"},
                                {"infoDescription", toString(loop_->mode())}});
  }
  const bool blocked = loop_ && loop_->mode() == mission::Mode::kBlocked;
  m["safetyState"] = {{"eStop", "NONE"}, {"fieldViolation", blocked}};
  return m;
}

void Agv::publishState() {
  publish_("state", state(), 1, false);
  last_key_ = changeKey();
  state_dirty_ = false;
}

Json Agv::factsheet() const {
  const mission::RobotConfig& c = *robot_.config;
  Json m = header("factsheet");
  m["typeSpecification"] = {
      {"seriesName", "mmh"},
      {"seriesDescription",
       "vision-guided mobile manipulator: one eye-in-hand camera guides base and arm"},
      {"agvKinematic", "DIFF"},
      {"agvClass", "CARRIER"},
      {"maxLoadMass", 1.0},
      {"localizationTypes", {"SPOT"}},
      {"navigationTypes", {"PHYSICAL_LINE_GUIDED"}}};
  m["physicalParameters"] = {{"speedMin", 0.0},
                             {"speedMax", c.navigation.tracking.steering.v_max_mps},
                             {"accelerationMax", c.base.max_wheel_accel_mps2},
                             {"decelerationMax", c.base.max_wheel_accel_mps2},
                             {"heightMax", c.base.height_m},
                             {"width", c.base.width_m},
                             {"length", c.base.length_m}};
  m["protocolLimits"] = {{"maxStringLens", Json::object()},
                         {"maxArrayLens", Json::object()},
                         {"timing",
                          {{"minStateInterval", 0.0},
                           {"defaultStateInterval", state_every_s},
                           {"visualizationInterval", visualization_every_s}}}};
  Json actions = Json::array();
  for (const char* t : {"pick", "drop"}) {
    actions.push_back({{"actionType", t}, {"actionScopes", {"NODE"}}});
  }
  for (const char* t : {"startPause", "stopPause", "cancelOrder", "stateRequest",
                        "factsheetRequest", "initPosition"}) {
    actions.push_back({{"actionType", t}, {"actionScopes", {"INSTANT"}}});
  }
  m["protocolFeatures"] = {{"optionalParameters", Json::array()}, {"agvActions", actions}};
  m["agvGeometry"] = Json::object();
  m["loadSpecification"] = {{"loadPositions", {"deck"}}};
  return m;
}

void Agv::publishFactsheet() { publish_("factsheet", factsheet(), 1, true); }

}  // namespace mmh::fleet
