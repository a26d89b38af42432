// Tests of the safety filter on the commanded acceleration (safety_filter.hpp).
#include <catch2/catch.hpp>

#include <array>
#include <string>
#include <cmath>
#include <random>
#include <vector>

#include "formation/safety_filter.hpp"

using namespace formation;
using V3 = Vec3<double>;

namespace {

template <class S> SafetyAgent<S> agent(const Vec3<S>& p, const Vec3<S>& v) {
  SafetyAgent<S> a;
  a.position = p;
  a.velocity = v;
  return a;
}

// N double integrators p'' = U, each with the nominal command of a PD law towards its goal
// (clipped to the acceleration box), filtered against all the others and the boxes; exact
// integration of U held over each step dt.
template <class S> struct Fleet {
  SafetyModel<S> model;
  std::vector<SafetyAgent<S>> agents;
  std::vector<Vec3<S>> goals;
  std::vector<AxisBox<S>> boxes;
  std::vector<SafetyData<S, 32>> data;
  S kp = S(2), kd = S(2.5);
  S min_distance = S(1e9);      // smallest centre distance seen
  S min_box_clearance = S(1e9);  // smallest distance from a centre to a box seen
  long infeasible = 0;

  void step(S dt) {
    const int n = int(agents.size());
    std::vector<SafetyAgent<S>> others(n > 1 ? n - 1 : 1);
    std::vector<Vec3<S>> U(n);
    for (int i = 0; i < n; ++i) {
      int m = 0;
      for (int j = 0; j < n; ++j)
        if (j != i) others[m++] = agents[j];
      Vec3<S> u_nom = kp * (goals[i] - agents[i].position) - kd * agents[i].velocity;
      u_nom = u_nom.cwiseMax(-model.max_acceleration).cwiseMin(model.max_acceleration);
      const auto r = safetyFilter(model, data[i], agents[i], ConstSpan<SafetyAgent<S>>(others.data(), m),
                                  ConstSpan<AxisBox<S>>(boxes.data(), int(boxes.size())), u_nom);
      U[i] = r.U;
      infeasible += r.infeasible;
    }
    for (int i = 0; i < n; ++i) {
      agents[i].position += agents[i].velocity * dt + S(0.5) * dt * dt * U[i];
      agents[i].velocity += dt * U[i];
    }
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j)
        min_distance = std::min(min_distance, (agents[i].position - agents[j].position).norm());
      for (const auto& b : boxes)
        min_box_clearance = std::min(min_box_clearance, signedDistance(b, agents[i].position));
    }
  }
  // Runs until every vehicle is within `tol` of its goal (returns the time) or t_end (returns -1).
  S run(S t_end, S dt = S(0.005), S tol = S(0.05)) {
    data.assign(agents.size(), SafetyData<S, 32>());
    for (S t = 0; t < t_end; t += dt) {
      step(dt);
      bool arrived = true;
      for (size_t i = 0; i < agents.size(); ++i) arrived = arrived && (agents[i].position - goals[i]).norm() < tol;
      if (arrived) return t + dt;
    }
    return S(-1);
  }
};

template <class S> Fleet<S> headOn(S tie_break) {
  Fleet<S> f;
  // The barrier's guarantee needs psi_1 = h' + alpha_1 h >= 0 when a row appears: a horizon
  // over the whole encounter (the vehicles start at rest, 6 or 8 m apart) makes it hold from t = 0.
  f.model.horizon = S(10);
  f.model.tie_break_angle = tie_break;
  f.agents = {agent<S>(Vec3<S>(-3, 0, 1), Vec3<S>::Zero()), agent<S>(Vec3<S>(3, 0, 1), Vec3<S>::Zero())};
  f.goals = {Vec3<S>(3, 0, 1), Vec3<S>(-3, 0, 1)};
  return f;
}

template <class S> Fleet<S> circleSwap(int n, S tie_break) {
  Fleet<S> f;
  // The barrier's guarantee needs psi_1 = h' + alpha_1 h >= 0 when a row appears: a horizon
  // over the whole encounter (the vehicles start at rest, 6 or 8 m apart) makes it hold from t = 0.
  f.model.horizon = S(10);
  f.model.tie_break_angle = tie_break;
  const S pi = S(3.14159265358979323846);
  for (int i = 0; i < n; ++i) {
    const S th = 2 * pi * S(i) / S(n);
    f.agents.push_back(agent<S>(Vec3<S>(4 * std::cos(th), 4 * std::sin(th), 1), Vec3<S>::Zero()));
    f.goals.push_back(Vec3<S>(-4 * std::cos(th), -4 * std::sin(th), 1));
  }
  return f;
}

}  // namespace

TEST_CASE("safety filter: the rows by hand for one neighbour and one box", "[safety]") {
  SafetyModel<double> m;  // d = 0.6, alpha = (4, 4), R = 0.15 + 0.2
  m.max_acceleration = 20;
  SafetyData<double, 4> data;
  SECTION("neighbour") {
    // p = p_i - p_j = (-1, 0, 0), v = (1, 0, 0): h = 1 - 0.36 = 0.64, h' = -2,
    // row 2 U_x <= 2 |v|^2 + 8 h' + 16 h = 2 - 16 + 10.24 = -3.76, so U_x <= -1.88.
    const SafetyAgent<double> self = agent<double>(V3(0, 0, 0), V3(1, 0, 0));
    const std::array<SafetyAgent<double>, 1> nb{{agent<double>(V3(1, 0, 0), V3::Zero())}};
    V3 a;
    double b;
    REQUIRE(neighbourRow(m, self, nb[0], a, b));
    CHECK((a - V3(2, 0, 0)).norm() == 0.0);
    CHECK(b == Approx(-3.76).epsilon(1e-14));
    const auto r = safetyFilter(m, data, self, ConstSpan<SafetyAgent<double>>(nb), ConstSpan<AxisBox<double>>(),
                                V3(0, 0.5, 0));
    CHECK(r.constraints == 1);
    CHECK(r.active);
    CHECK_FALSE(r.infeasible);
    CHECK((r.U - V3(-1.88, 0.5, 0)).norm() <= 1e-14);
    // the neighbour's known acceleration (braking towards i: a_j = (-1, 0, 0)) moves b by 2 p'a_j
    SafetyAgent<double> braking = nb[0];
    braking.acceleration = V3(-1, 0, 0);
    REQUIRE(neighbourRow(m, self, braking, a, b));
    CHECK(b == Approx(-3.76 - 2.0).epsilon(1e-14));
    // beyond the horizon: no row
    CHECK_FALSE(neighbourRow(m, self, agent<double>(V3(3.01, 0, 0), V3::Zero()), a, b));
  }
  SECTION("box") {
    // box [2,3] x [-1,1] x [0,5]; p = (0, 0.5, 1), v = (1, 0.5, 0): c = (2, 0.5, 1), n = (-2, 0, 0),
    // only x outside the slab: sum v_C^2 = 1; h = 4 - 0.35^2 = 3.8775, h' = -4,
    // row 4 U_x <= 2 + 8 (-4) + 16 h = 32.04, so U_x <= 8.01.
    AxisBox<double> box;
    box.min = V3(2, -1, 0);
    box.max = V3(3, 1, 5);
    const SafetyAgent<double> self = agent<double>(V3(0, 0.5, 1), V3(1, 0.5, 0));
    V3 a;
    double b;
    REQUIRE(boxRow(m, self, box, a, b) == 1);
    CHECK((a - V3(4, 0, 0)).norm() == 0.0);
    CHECK(b == Approx(32.04).epsilon(1e-14));
    const std::array<AxisBox<double>, 1> boxes{{box}};
    const auto r = safetyFilter(m, data, self, ConstSpan<SafetyAgent<double>>(), ConstSpan<AxisBox<double>>(boxes),
                                V3(10, 30, 0));
    CHECK(r.constraints == 1);
    CHECK((r.U - V3(8.01, 20, 0)).norm() <= 1e-13);  // the x row and the y bound
    // a centre inside the box: no row, reported
    CHECK(boxRow(m, agent<double>(V3(2.5, 0, 1), V3::Zero()), box, a, b) == -1);
    const auto in = safetyFilter(m, data, agent<double>(V3(2.5, 0, 1), V3::Zero()), ConstSpan<SafetyAgent<double>>(),
                                 ConstSpan<AxisBox<double>>(boxes), V3(1, 0, 0));
    CHECK(in.inside == 1);
    CHECK(in.infeasible);
    CHECK(data.infeasible_calls == 1);
  }
  SECTION("capacity: rows beyond MaxConstraints are dropped and counted") {
    std::array<SafetyAgent<double>, 6> nb;
    for (int j = 0; j < 6; ++j) nb[j] = agent<double>(V3(1, 0.1 * j, 0), V3::Zero());
    const auto r = safetyFilter(m, data, agent<double>(V3::Zero(), V3::Zero()), ConstSpan<SafetyAgent<double>>(nb),
                                ConstSpan<AxisBox<double>>(), V3::Zero());
    CHECK(r.constraints == 4);
    CHECK(r.dropped == 2);
  }
  SECTION("model checks") {
    CHECK(safetyModelError(m) == nullptr);
    SafetyModel<double> bad = m;
    bad.min_separation = 0.25;  // below 2 * vehicle_radius
    CHECK(std::string(safetyModelError(bad)) == "min_separation");
    bad = m;
    bad.horizon = 0.5;
    CHECK(std::string(safetyModelError(bad)) == "horizon");
    bad = m;
    bad.alpha[1] = 0;
    CHECK(std::string(safetyModelError(bad)) == "alpha");
  }
}

TEST_CASE("safety filter: a head-on pair never closes below min_separation", "[safety]") {
  for (double tie : {0.0, 0.05}) {
    Fleet<double> f = headOn(tie);
    f.agents[1].position.y() = 0.0;  // exactly symmetric
    f.run(20.0);
    INFO("tie_break_angle " << tie << ": closest approach " << f.min_distance);
    CHECK(f.min_distance >= f.model.min_separation * (1 - 1e-3));
    CHECK(f.infeasible == 0);
  }
  // without the filter the same nominal laws collide (the test's premise)
  Fleet<double> raw = headOn(0.0);
  double closest = 1e9;
  for (double t = 0; t < 10; t += 0.005) {
    for (int i = 0; i < 2; ++i) {
      const V3 u = (raw.kp * (raw.goals[i] - raw.agents[i].position) - raw.kd * raw.agents[i].velocity)
                       .cwiseMax(-8.0).cwiseMin(8.0);
      raw.agents[i].position += raw.agents[i].velocity * 0.005 + 0.5 * 0.005 * 0.005 * u;
      raw.agents[i].velocity += 0.005 * u;
    }
    closest = std::min(closest, (raw.agents[0].position - raw.agents[1].position).norm());
  }
  CHECK(closest < 0.1);
}

TEST_CASE("safety filter: a point driven at a wall stops at obstacle_margin", "[safety]") {
  Fleet<double> f;
  AxisBox<double> wall;
  wall.min = V3(2, -5, -5);
  wall.max = V3(3, 5, 5);
  f.boxes = {wall};
  f.agents = {agent<double>(V3(0, 0, 0), V3::Zero())};
  f.goals = {V3(6, 0, 0)};  // behind the wall
  CHECK(f.run(30.0) < 0);    // never arrives
  const double R = f.model.vehicle_radius + f.model.obstacle_margin;
  INFO("closest centre-to-wall distance " << f.min_box_clearance);
  CHECK(f.min_box_clearance >= R * (1 - 1e-3));
  // it comes to rest at the margin, pressed against it by the nominal law
  CHECK(f.agents[0].position.x() == Approx(2 - R).margin(2e-3));
  CHECK(f.agents[0].velocity.norm() < 1e-3);
  CHECK(f.infeasible == 0);
}

TEST_CASE("safety filter: the tie-break resolves symmetric swaps that stall without it", "[safety]") {
  SECTION("two vehicles head-on") {
    Fleet<double> plain = headOn(0.0);
    const double t_plain = plain.run(40.0);
    Fleet<double> tied = headOn(0.05);
    const double t_tied = tied.run(40.0);
    INFO("time to swap: without tie-break " << t_plain << " s (-1: never), with " << t_tied << " s");
    CHECK(t_plain < 0);  // deadlock: both stopped facing each other
    CHECK((plain.agents[0].position - plain.goals[0]).norm() > 2.0);
    CHECK(t_tied > 0);
    CHECK(tied.min_distance >= tied.model.min_separation * (1 - 1e-3));
  }
  SECTION("six vehicles on a circle to the antipodal slots") {
    Fleet<double> plain = circleSwap(6, 0.0);
    const double t_plain = plain.run(60.0);
    Fleet<double> tied = circleSwap(6, 0.05);
    const double t_tied = tied.run(60.0);
    INFO("time to swap: without tie-break " << t_plain << " s (-1: never), with " << t_tied << " s");
    CHECK(t_plain < 0);
    CHECK(t_tied > 0);
    CHECK(plain.min_distance >= plain.model.min_separation * (1 - 1e-3));
    CHECK(tied.min_distance >= tied.model.min_separation * (1 - 1e-3));
  }
}

TEST_CASE("safety filter: float agrees with double", "[safety][float]") {
  Fleet<double> fd = circleSwap(6, 0.05);
  Fleet<float> ff = circleSwap(6, 0.05f);
  const double td = fd.run(60.0);
  const float tf = ff.run(60.0f);
  REQUIRE(td > 0);
  REQUIRE(tf > 0);
  CHECK(std::abs(double(tf) - td) <= 0.05 * td);
  CHECK(ff.min_distance >= ff.model.min_separation * (1 - 2e-3f));
  // one call, same data: the same command to float precision
  SafetyModel<float> mf;
  SafetyModel<double> md;
  SafetyData<float, 8> df;
  SafetyData<double, 8> dd;
  const std::array<SafetyAgent<double>, 2> nd{{agent<double>(V3(1, 0.2, 0), V3(-1, 0, 0)),
                                               agent<double>(V3(-0.3, 0.9, 0.1), V3(0, -0.5, 0))}};
  const std::array<SafetyAgent<float>, 2> nf{{agent<float>(nd[0].position.cast<float>(), nd[0].velocity.cast<float>()),
                                              agent<float>(nd[1].position.cast<float>(), nd[1].velocity.cast<float>())}};
  const V3 u_nom(3, 2, 0);
  const auto rd = safetyFilter(md, dd, agent<double>(V3::Zero(), V3(1, 1, 0)), ConstSpan<SafetyAgent<double>>(nd),
                               ConstSpan<AxisBox<double>>(), u_nom);
  const auto rf = safetyFilter(mf, df, agent<float>(Vec3<float>::Zero(), Vec3<float>(1, 1, 0)),
                               ConstSpan<SafetyAgent<float>>(nf), ConstSpan<AxisBox<float>>(), u_nom.cast<float>());
  REQUIRE(rd.active);
  CHECK((rf.U.cast<double>() - rd.U).norm() <= 1e-4 * (1 + rd.U.norm()));
}

TEST_CASE("safety filter: a rotated pairwise row implies the exact one over the acceleration box", "[safety]") {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SafetyModel<double> exact, rotated;
  rotated.tie_break_angle = 0.05;
  int tested = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const SafetyAgent<double> self = agent<double>(V3(u(rng), u(rng), u(rng)), 3 * V3(u(rng), u(rng), u(rng)));
    const SafetyAgent<double> other =
        agent<double>(self.position + 2 * V3(u(rng), u(rng), u(rng)), 3 * V3(u(rng), u(rng), u(rng)));
    V3 a, ar;
    double b, br;
    if (!neighbourRow(exact, self, other, a, b)) continue;
    REQUIRE(neighbourRow(rotated, self, other, ar, br));
    CHECK(ar.z() == a.z());
    CHECK(std::abs(ar.norm() - a.norm()) <= 1e-12 * a.norm());
    for (int k = 0; k < 50; ++k) {
      const V3 U = exact.max_acceleration * V3(u(rng), u(rng), u(rng));
      if (ar.dot(U) <= br) {
        ++tested;
        if (!(a.dot(U) <= b + 1e-12 * (1 + std::abs(b)))) FAIL("a command the rotated row admits breaks the exact row");
      }
    }
  }
  CHECK(tested > 1000);
}
