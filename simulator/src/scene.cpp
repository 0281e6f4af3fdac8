#include "e2vins/sim/scene.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace e2vins {
namespace sim {

const char* toString(DynamicLevel level) {
  switch (level) {
    case DynamicLevel::kNone: return "none";
    case DynamicLevel::kLow: return "low";
    case DynamicLevel::kMid: return "mid";
    case DynamicLevel::kHigh: return "high";
  }
  return "?";
}

bool parseDynamicLevel(const std::string& text, DynamicLevel* level) {
  for (DynamicLevel l : {DynamicLevel::kNone, DynamicLevel::kLow, DynamicLevel::kMid, DynamicLevel::kHigh}) {
    if (text == toString(l)) {
      *level = l;
      return true;
    }
  }
  return false;
}

SpeedProfile::SpeedProfile(std::vector<Knot> knots) : knots_(std::move(knots)) {
  std::sort(knots_.begin(), knots_.end(), [](const Knot& a, const Knot& b) { return a.t < b.t; });
}

double SpeedProfile::speed(double t) const {
  if (knots_.empty()) return 0.0;
  if (t <= knots_.front().t) return knots_.front().v;
  if (t >= knots_.back().t) return knots_.back().v;
  for (size_t k = 1; k < knots_.size(); ++k) {
    if (t <= knots_[k].t) {
      const Knot &a = knots_[k - 1], &b = knots_[k];
      const double span = b.t - a.t;
      return span > 0.0 ? a.v + (b.v - a.v) * (t - a.t) / span : b.v;
    }
  }
  return knots_.back().v;
}

double SpeedProfile::distance(double t) const {
  if (knots_.empty()) return 0.0;
  // Antiderivative relative to the first knot; trapezoids are exact here.
  auto antiderivative = [this](double x) {
    const Knot& first = knots_.front();
    if (x <= first.t) return first.v * (x - first.t);
    double s = 0.0;
    for (size_t k = 1; k < knots_.size(); ++k) {
      const Knot &a = knots_[k - 1], &b = knots_[k];
      if (x <= b.t) {
        const double vx = speed(x);
        return s + 0.5 * (a.v + vx) * (x - a.t);
      }
      s += 0.5 * (a.v + b.v) * (b.t - a.t);
    }
    return s + knots_.back().v * (x - knots_.back().t);
  };
  return antiderivative(t) - antiderivative(0.0);
}

double Scene::facadeHeight(int side, double x) const {
  const auto& list = buildings[side];
  auto it = std::upper_bound(list.begin(), list.end(), x,
                             [](double value, const Building& b) { return value < b.x0; });
  if (it == list.begin()) return -1.0;
  --it;
  return x <= it->x1 ? it->height : -1.0;
}

namespace {

struct LevelSpec {
  double oncoming, overtaking, crossing_car, pedestrian_crossing, pedestrian_walking, truck;
  double truck_crossing;
  double size;
};

LevelSpec specFor(DynamicLevel level) {
  switch (level) {
    case DynamicLevel::kNone: return {0, 0, 0, 0, 0, 0, 0, 1.0};
    case DynamicLevel::kLow: return {0.04, 0.025, 0.02, 0.08, 0.05, 0.0, 0.0, 0.9};
    case DynamicLevel::kMid: return {0.08, 0.05, 0.04, 0.15, 0.1, 0.02, 0.03, 1.0};
    case DynamicLevel::kHigh: return {0.15, 0.1, 0.07, 0.3, 0.2, 0.05, 0.12, 1.15};
  }
  return {0, 0, 0, 0, 0, 0, 0, 1.0};
}

// Cruise at v, brake over `ramp` s to a stop at t_stop, wait `wait` s, speed up again.
SpeedProfile stopAndGo(double v, double t_stop, double wait, double ramp) {
  return SpeedProfile({{t_stop - ramp, v}, {t_stop, 0.0}, {t_stop + wait, 0.0}, {t_stop + wait + ramp, v}});
}

class Builder {
 public:
  Builder(uint64_t seed, const Trajectory& trajectory, double duration, Scene* scene)
      : rng_(seed * 2654435761ull + 99), trajectory_(trajectory), duration_(duration), scene_(scene) {}

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng_); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }
  double egoX(double t) { return trajectory_.at(std::clamp(t, 0.0, duration_)).p.x(); }
  // Half the time, a flat-coloured mover (its interior barely fires events).
  int moverTexture() { return chance(0.5) ? kFlatTexture : 4; }
  static constexpr int kFlatTexture = 5;

  // Evenly spread event times with jitter: `rate` per second over the run.
  std::vector<double> times(double rate, double lead) {
    std::vector<double> out;
    const double span = duration_ + 2.0 * lead;
    const int n = static_cast<int>(std::lround(rate * span));
    for (int k = 0; k < n; ++k) out.push_back(-lead + span * (k + uniform(0.1, 0.9)) / n);
    return out;
  }

  void add(Agent agent, double t_ref, const Eigen::Vector3d& at_ref) {
    // Place the agent so that it is at `at_ref` at time t_ref.
    agent.start = at_ref - agent.direction * agent.profile.distance(t_ref);
    agent.tex_offset = Eigen::Vector2f(uniform(0, 10), uniform(0, 10));
    agent.gain = static_cast<float>(uniform(0.6, 1.3));
    scene_->agents.push_back(agent);
  }

  void staticWorld(double x_min, double x_max) {
    for (int side = 0; side < 2; ++side) {
      double x = x_min;
      while (x < x_max) {
        if (chance(0.15)) {
          x += uniform(6.0, 10.0);  // side street
          continue;
        }
        const double len = uniform(8.0, 25.0);
        scene_->buildings[side].push_back({x, x + len, uniform(5.0, 18.0), static_cast<float>(uniform(0.7, 1.2))});
        x += len;
      }
    }
    const double sign[2] = {1.0, -1.0};
    for (int side = 0; side < 2; ++side) {
      const double s = sign[side];
      for (double x = x_min + uniform(0, 8); x < x_max; x += uniform(6.0, 15.0)) {  // poles
        const double y = s * (scene_->road_half_width + 1.0);
        box({x - 0.08, y - 0.08, 0.0}, {x + 0.08, y + 0.08, uniform(2.5, 4.0)}, 3);
      }
      for (double x = x_min + uniform(0, 20); x < x_max; x += uniform(8.0, 30.0)) {  // parked cars
        const double y = s * (scene_->road_half_width + 0.6);
        box({x - 2.1, y - 0.9, 0.0}, {x + 2.1, y + 0.9, 1.5}, 4);
      }
      for (double x = x_min + uniform(0, 20); x < x_max; x += uniform(10.0, 35.0)) {  // kiosks, bins
        const double depth = uniform(0.6, 1.2), wall = scene_->facade_y[side];
        const double y_in = wall - s * 0.01, y_out = wall - s * depth;
        box({x, std::min(y_in, y_out), 0.0}, {x + uniform(1.0, 3.0), std::max(y_in, y_out), uniform(1.0, 2.5)}, 3);
      }
    }
    std::sort(scene_->boxes.begin(), scene_->boxes.end(),
              [](const StaticBox& a, const StaticBox& b) { return a.lo.x() < b.lo.x(); });
  }

  void agents(const LevelSpec& spec) {
    const double ego_speed = std::max(trajectory_.meanSpeed(), 0.0);
    const Eigen::Vector3d car(2.1 * spec.size, 0.9 * spec.size, 0.75 * spec.size);
    const Eigen::Vector3d truck(5.0 * spec.size, 1.25 * spec.size, 1.6 * spec.size);
    const Eigen::Vector3d person(0.25 * spec.size, 0.2 * spec.size, 0.87 * spec.size);

    auto oncoming = [&](const Eigen::Vector3d& half, const char* kind, double rate) {
      for (double t_m : times(rate, 8.0)) {
        Agent a;
        a.kind = kind;
        a.half_size = half;
        a.direction = -Eigen::Vector3d::UnitX();
        a.texture = 4;
        const double v = uniform(7.0, 11.0);
        a.profile = chance(0.35) ? stopAndGo(v, t_m - uniform(2.0, 5.0), uniform(1.5, 3.5), 1.5)
                                 : SpeedProfile({{0.0, v}});
        add(a, t_m, {egoX(t_m), 2.6 + uniform(-0.2, 0.2), half.z()});
      }
    };
    oncoming(car, "car_oncoming", spec.oncoming);
    oncoming(truck, "truck_oncoming", spec.truck);

    for (double t_m : times(spec.overtaking, 10.0)) {
      Agent a;
      a.kind = "car_overtaking";
      a.half_size = car;
      a.direction = Eigen::Vector3d::UnitX();
      a.texture = 4;
      const double v = ego_speed + uniform(2.5, 5.0);
      a.profile = chance(0.35) ? stopAndGo(v, t_m + uniform(2.0, 5.0), uniform(2.0, 4.0), 1.5)
                               : SpeedProfile({{0.0, v}});
      add(a, t_m, {egoX(t_m), -2.8 + uniform(-0.15, 0.15), car.z()});
    }

    // Crossers reach the road centre at t_c, well ahead of the camera, and
    // may wait at the kerb first. They are off the ego lane before it arrives.
    auto crossing = [&](const Eigen::Vector3d& along, const char* kind, double rate, double v_lo,
                        double v_hi, double kerb, double ramp, double p_stop, int texture, double ahead_lo,
                        double ahead_hi) {
      for (double t_c : times(rate, 4.0)) {
        Agent a;
        a.kind = kind;
        a.half_size = Eigen::Vector3d(along.y(), along.x(), along.z());  // long side across the street
        const double dir = chance(0.5) ? 1.0 : -1.0;
        a.direction = Eigen::Vector3d(0.0, dir, 0.0);
        a.texture = texture;
        const double v = uniform(v_lo, v_hi);
        if (chance(p_stop)) {
          const double wait = uniform(1.0, 3.0);
          const double t_go = t_c - ramp - (kerb - 0.5 * v * ramp) / v;
          a.profile = stopAndGo(v, t_go - wait, wait, ramp);
        } else {
          a.profile = SpeedProfile({{0.0, v}});
        }
        add(a, t_c, {egoX(t_c) + uniform(ahead_lo, ahead_hi), 0.0, along.z()});
      }
    };
    crossing(car, "car_crossing", spec.crossing_car, 4.0, 7.0, 5.5, 1.0, 0.4, 4, 15.0, 35.0);
    crossing(person, "pedestrian_crossing", spec.pedestrian_crossing, 1.0, 1.6, 4.3, 0.3, 0.5, 3, 15.0, 35.0);
    // Long vehicles crossing nearer fill much of the view for seconds: the case that drags plain VIO.
    crossing(truck, "truck_crossing", spec.truck_crossing, 3.0, 6.0, 8.0, 1.5, 0.3, 4, 14.0, 28.0);

    for (double t_m : times(spec.pedestrian_walking, 6.0)) {
      Agent a;
      a.kind = "pedestrian_walking";
      a.half_size = person;
      const double dir = chance(0.5) ? 1.0 : -1.0;
      a.direction = Eigen::Vector3d(dir, 0.0, 0.0);
      a.texture = 3;
      const double v = uniform(1.0, 1.6);
      a.profile = chance(0.5) ? stopAndGo(v, t_m + uniform(-3.0, 3.0), uniform(1.0, 4.0), 0.3)
                              : SpeedProfile({{0.0, v}});
      const double y = (chance(0.5) ? 1.0 : -1.0) * (scene_->road_half_width + 2.2);
      add(a, t_m, {egoX(t_m) + uniform(5.0, 30.0), y, person.z()});
    }
  }

  // A vehicle crossing the street (along y) at x, through y = 0 at t_c.
  void crossingVehicle(double x, double t_c, double v, const std::string& kind, const Eigen::Vector3d& half) {
    Agent a;
    a.kind = kind;
    a.half_size = half;  // x: across the ego street, y: along the crossing one
    a.direction = Eigen::Vector3d(0.0, chance(0.5) ? 1.0 : -1.0, 0.0);
    a.texture = moverTexture();
    a.profile = SpeedProfile({{0.0, v}});
    add(a, t_c, {x, 0.0, half.z()});
  }

  // A car, van or bus: 35 % buses, 25 % vans.
  struct VehicleShape {
    const char* type;
    double half_length, half_width, half_height;
  };
  VehicleShape vehicleShape() {
    const double pick = uniform(0.0, 1.0);
    // Braced lists evaluate left to right: length, then height, as always drawn.
    if (pick < 0.35) return {"bus", uniform(5.0, 6.2), 1.25, uniform(1.45, 1.7)};
    if (pick < 0.6) return {"van", uniform(2.4, 3.0), 1.0, uniform(1.0, 1.25)};
    return {"car", uniform(1.9, 2.3), 0.9, uniform(0.7, 0.8)};
  }

  // Car, van or bus, as x/y/z half extents for a crosser (long side along y).
  Eigen::Vector3d crosserSize(std::string* kind) {
    const VehicleShape shape = vehicleShape();
    *kind = std::string(shape.type) + "_crossing";
    return {shape.half_width, shape.half_length, shape.half_height};
  }

  // Close crossing traffic in the first seconds: the window that
  // initializes sees it. Each crosser is off the ego lane before the camera
  // reaches it. With a lead vehicle they cross that far beyond its front.
  void moversFromStart(const Agent* lead = nullptr) {
    const int n = 2 + static_cast<int>(uniform(0.0, 2.99));
    for (int k = 0; k < n; ++k) {
      const double t_c = uniform(0.2, 3.5);
      std::string kind;
      const Eigen::Vector3d half = crosserSize(&kind);
      crossingVehicle(egoX(t_c) + leadFrontGap(lead, t_c) + uniform(10.0, 18.0), t_c, uniform(4.0, 8.0), kind,
                      half);
    }
    for (int k = 0; k < 3; ++k) {  // pedestrians crossing close ahead
      Agent a;
      a.kind = "pedestrian_crossing";
      a.half_size = Eigen::Vector3d(0.2, 0.25, 0.87);
      a.direction = Eigen::Vector3d(0.0, chance(0.5) ? 1.0 : -1.0, 0.0);
      a.texture = chance(0.5) ? kFlatTexture : 3;
      a.profile = SpeedProfile({{0.0, uniform(1.0, 1.6)}});
      const double t_c = uniform(0.0, 3.0);
      add(a, t_c, {egoX(t_c) + leadFrontGap(lead, t_c) + uniform(8.0, 14.0), uniform(-1.0, 1.0), 0.87});
    }
  }

  // stop_and_go's lead: a car, van or bus in the ego lane on the camera's
  // warped clock at the camera's mean speed, so it brakes, waits and pulls
  // away with the camera and barely moves in the image: a mover that looks
  // static. Its rear is 7.5-10.5 m ahead of the camera's mean path, plus a
  // drift of 1-1.5 m (period 8-16 s on that clock) so it is not rigid with
  // the camera: 6-12 m, and the camera's own sway (< 0.75 m) on top.
  // Returns its index in the scene.
  size_t leadVehicle() {
    const VehicleShape shape = vehicleShape();
    Agent a;
    a.kind = std::string(shape.type) + "_lead";
    a.half_size = Eigen::Vector3d(shape.half_length, shape.half_width, shape.half_height);
    a.direction = Eigen::Vector3d::UnitX();
    a.texture = moverTexture();
    a.clock = trajectory_.clock();
    a.profile = SpeedProfile({{0.0, trajectory_.meanSpeed()}});
    a.drift.amp = {uniform(1.0, 1.5), 0.0};
    a.drift.freq = {2.0 * M_PI / uniform(8.0, 16.0), 0.0};
    a.drift.phase = {uniform(0.0, 2.0 * M_PI), 0.0};
    const double rear_gap = uniform(7.5, 10.5);
    // The camera's mean path is x = meanSpeed() * tau(t), 0 at clock time 0.
    add(a, 0.0, {rear_gap + a.half_size.x(), 0.0, a.half_size.z()});
    return scene_->agents.size() - 1;
  }

  // The level's crossers clear the ego lane before the camera arrives, not
  // before the lead does: any agent that would run into the lead is left
  // out, as if it had waited for it.
  void dropAgentsHitting(size_t lead_index) {
    const Agent lead = scene_->agents[lead_index];
    std::vector<Agent> kept;
    for (size_t k = 0; k < scene_->agents.size(); ++k) {
      if (k == lead_index || !runsInto(scene_->agents[k], lead)) kept.push_back(scene_->agents[k]);
    }
    scene_->agents = std::move(kept);
  }

  // Whether the boxes of a and b come closer than kClearance on the ground
  // at some time of the sequence. Sampled every kStep s; the closing speed
  // times the step widens the clearance, so no contact falls between samples.
  bool runsInto(const Agent& a, const Agent& b) const {
    static constexpr double kStep = 0.05, kClearance = 0.1;  // s, m
    const int steps = static_cast<int>(std::ceil(duration_ / kStep));
    for (int i = 0; i <= steps; ++i) {
      const double t = std::min(i * kStep, duration_);
      const Eigen::Vector3d gap = (a.center(t) - b.center(t)).cwiseAbs() - a.half_size - b.half_size;
      const Eigen::Vector3d closing = (a.direction * a.speed(t) - b.direction * b.speed(t)).cwiseAbs() * kStep;
      if (gap.x() < kClearance + closing.x() && gap.y() < kClearance + closing.y()) return true;
    }
    return false;
  }

  // The lead vehicle, the movers from the start beyond it, and no traffic through it.
  void leadWithTraffic() {
    const size_t lead = leadVehicle();
    const Agent lead_copy = scene_->agents[lead];  // moversFromStart grows the vector
    moversFromStart(&lead_copy);
    dropAgentsHitting(lead);
  }

  // The camera stops 5-8 m before a crossing street and waits while
  // vehicles (buses among them) and pedestrians cross; the traffic ends
  // before it drives on. The crossing street is a gap in the static world.
  void junction(const TimeWarp& warp) {
    const double x_stop = trajectory_.at(warp.t_stop).p.x();
    const double x_c = x_stop + uniform(5.0, 8.0) + 1.25;
    clearStatic(x_c - 7.0, x_c + 7.0);
    const double t_begin = warp.t_stop - warp.ramp, t_end = warp.resumeTime() - 1.5;
    for (double lane : {-1.7, 1.7}) {
      for (double t = t_begin + uniform(0.0, 1.5); t < t_end;) {
        std::string kind;
        const Eigen::Vector3d half = crosserSize(&kind);
        const double v = uniform(4.0, 9.0);
        crossingVehicle(x_c + lane, t, v, kind, half);
        t += (2.0 * half.y() + uniform(2.0, 12.0)) / v;
      }
    }
    const int walkers = 2 + static_cast<int>(uniform(0.0, 4.99));
    for (int k = 0; k < walkers; ++k) {
      Agent a;
      a.kind = "pedestrian_crossing";
      a.half_size = Eigen::Vector3d(0.2, 0.25, uniform(0.8, 0.92));
      a.direction = Eigen::Vector3d(0.0, chance(0.5) ? 1.0 : -1.0, 0.0);
      a.texture = chance(0.5) ? kFlatTexture : 3;
      a.profile = SpeedProfile({{0.0, uniform(1.0, 1.6)}});
      add(a, uniform(warp.t_stop, t_end), {x_stop + uniform(2.5, 4.5), 0.0, a.half_size.z()});
    }
  }

 private:
  // How far ahead of the camera the lead's front is at t (0 without a lead).
  double leadFrontGap(const Agent* lead, double t) {
    return lead ? lead->center(t).x() + lead->half_size.x() - egoX(t) : 0.0;
  }

  // Removes buildings and boxes that overlap [x0, x1] (a side street).
  void clearStatic(double x0, double x1) {
    for (auto& side : scene_->buildings) {
      side.erase(std::remove_if(side.begin(), side.end(),
                                [&](const Building& b) { return b.x1 > x0 && b.x0 < x1; }),
                 side.end());
    }
    auto& boxes = scene_->boxes;
    boxes.erase(std::remove_if(boxes.begin(), boxes.end(),
                               [&](const StaticBox& b) { return b.hi.x() > x0 && b.lo.x() < x1; }),
                boxes.end());
  }

  void box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, int texture) {
    StaticBox b;
    b.lo = lo;
    b.hi = hi;
    b.texture = texture;
    b.gain = static_cast<float>(uniform(0.6, 1.25));
    b.tex_offset = Eigen::Vector2f(uniform(0, 10), uniform(0, 10));
    scene_->boxes.push_back(b);
  }

  std::mt19937_64 rng_;
  const Trajectory& trajectory_;
  double duration_;
  Scene* scene_;
};

}  // namespace

Scene Scene::build(DynamicLevel level, uint64_t seed, double duration, const Trajectory& trajectory,
                   Scenario scenario) {
  Scene scene;
  // Small texel maps (<= 256 KB per level 0) keep sampling in cache; 2-3 cm
  // texels match a DAVIS346 pixel at ~5 m, nearer surfaces are magnified.
  scene.textures.emplace_back(TextureStyle::kGround, 512, 0.02, seed * 31 + 1);
  scene.textures.emplace_back(TextureStyle::kFacade, 512, 0.03, seed * 31 + 2);
  scene.textures.emplace_back(TextureStyle::kFacade, 512, 0.03, seed * 31 + 3);
  scene.textures.emplace_back(TextureStyle::kObject, 256, 0.02, seed * 31 + 4);
  scene.textures.emplace_back(TextureStyle::kVehicle, 256, 0.02, seed * 31 + 5);
  scene.textures.emplace_back(TextureStyle::kFlat, 256, 0.02, seed * 31 + 6);
  Builder builder(seed, trajectory, duration, &scene);
  const double x0 = trajectory.at(0.0).p.x(), x1 = trajectory.at(duration).p.x();
  builder.staticWorld(std::min(x0, x1) - 60.0, std::max(x0, x1) + 200.0);
  builder.agents(specFor(level));
  // Drawn after the level's world, so a street scene is the same with or
  // without the scenario code.
  if (scenario == Scenario::kStopAndGo) {
    builder.leadWithTraffic();
  } else if (scenario != Scenario::kStreet) {
    builder.moversFromStart();
  }
  if (scenario == Scenario::kJunctionStop && !trajectory.stops().empty()) builder.junction(trajectory.stops().front());
  return scene;
}

}  // namespace sim
}  // namespace e2vins
