// Leader trajectories and the virtual-leader formation (eq. 3).
#include <catch2/catch.hpp>

#include <formation/trajectory.hpp>
#include <formation/virtual_leader.hpp>

using namespace formation;
using V3 = Vec3<double>;

namespace {
// Checks velocity, acceleration and yaw derivatives of `traj` against central differences.
template <class Traj> void checkDerivatives(const Traj& traj, double t0, double t1, int samples, double tol) {
  const double h = 1e-5;
  for (int i = 0; i <= samples; ++i) {
    const double t = t0 + (t1 - t0) * i / samples;
    const auto s = traj(t), sp = traj(t + h), sm = traj(t - h);
    const V3 v_fd = (sp.position - sm.position) / (2 * h);
    const V3 a_fd = (sp.velocity - sm.velocity) / (2 * h);
    INFO("t = " << t);
    CHECK((s.velocity - v_fd).norm() < tol * (1 + s.velocity.norm()));
    CHECK((s.acceleration - a_fd).norm() < tol * (1 + s.acceleration.norm()));
    const double yaw_fd = wrapAngle(sp.yaw - sm.yaw) / (2 * h);
    const double yaw_acc_fd = (sp.yaw_rate - sm.yaw_rate) / (2 * h);
    CHECK(s.yaw_rate == Approx(yaw_fd).margin(tol));
    CHECK(s.yaw_acceleration == Approx(yaw_acc_fd).margin(tol));
  }
}
}  // namespace

TEST_CASE("spiral: the paper's Scenario 1 leader (eq. 30) and its derivatives", "[trajectory]") {
  SpiralTrajectory<double> sp;  // defaults: centre (0,0,5), r 5, period 20, climb 0.5
  sp.yaw_offset = M_PI / 2;
  const double t = 7.3, w = 2 * M_PI / 20;
  const auto s = sp(t);
  CHECK(s.position.x() == Approx(5 * std::cos(w * t)));
  CHECK(s.position.y() == Approx(5 * std::sin(w * t)));
  CHECK(s.position.z() == Approx(0.5 * t + 5));
  CHECK(s.yaw == Approx(w * t + M_PI / 2));
  checkDerivatives(sp, 0.0, 20.0, 40, 1e-6);
}

TEST_CASE("harmonic: the authors' inspection path exactly", "[trajectory]") {
  const auto h = HarmonicTrajectory<double>::inspectionPath();
  for (double t : {0.0, 3.7, 11.0, 25.5, 31.9}) {
    const auto s = h(t);
    INFO("t = " << t);
    CHECK(s.position.x() == Approx(10 * std::sin(t / 20) + 2 * std::cos(t / 40)));
    CHECK(s.position.y() == Approx(15 * std::cos(t / 15) - 5 * std::sin(t / 5) - 15));
    const double st = std::sin(t / 2);
    CHECK(s.position.z() == Approx(0.5 * st - st * st + 2));
    CHECK(s.yaw == Approx(std::atan2(s.velocity.y(), s.velocity.x())));
  }
  checkDerivatives(h, 0.0, 32.0, 64, 1e-5);
}

TEST_CASE("waypoints: continuous position, velocity, acceleration, peak speed, holds the end", "[trajectory]") {
  const std::vector<V3> pts = {V3(0, 0, 2), V3(4, 0, 2), V3(4, 3, 3), V3(4, 3, 6), V3(0, 0, 6)};
  YawMode<double> yaw;  // heading
  const auto w = WaypointTrajectory<double>::make(pts, 1.5, yaw, 1.0);
  checkDerivatives(w, 0.0, w.endTime(), 400, 2e-4);
  // Continuity across every phase boundary.
  for (const auto& ph : w.phases) {
    const double tb = ph.t0;
    const auto a = w(tb - 1e-9), b = w(tb + 1e-9);
    CHECK((a.position - b.position).norm() < 1e-6);
    CHECK((a.velocity - b.velocity).norm() < 1e-6);
    CHECK((a.acceleration - b.acceleration).norm() < 1e-5);
    CHECK(std::abs(a.yaw - b.yaw) < 1e-6);
  }
  // Passes through every point; peak speed equals `speed` on a leg.
  double vmax = 0;
  for (int i = 0; i <= 20000; ++i) vmax = std::max(vmax, w(w.endTime() * i / 20000).velocity.norm());
  CHECK(vmax == Approx(1.5).epsilon(1e-4));
  CHECK((w(-1.0).position - pts.front()).norm() < 1e-12);
  const auto end = w(w.endTime() + 100);
  CHECK((end.position - pts.back()).norm() < 1e-12);
  CHECK(end.velocity.norm() == 0.0);
  // Heading of the last leg (towards -x,-y): atan2(-3, -4), up to 2 pi.
  CHECK(wrapAngle(end.yaw - std::atan2(-3.0, -4.0)) == Approx(0.0).margin(1e-9));
  // Vertical leg keeps the previous heading.
  bool found_vertical = false;
  for (const auto& ph : w.phases)
    if ((ph.to - ph.from).head<2>().norm() < 1e-12 && (ph.to - ph.from).norm() > 0) {
      found_vertical = true;
      CHECK(ph.yaw_from == ph.yaw_to);
    }
  CHECK(found_vertical);
}

TEST_CASE("waypoints with fixed yaw never turn", "[trajectory]") {
  YawMode<double> yaw;
  yaw.heading = false;
  yaw.fixed = 0.3;
  const auto w = WaypointTrajectory<double>::make({V3(0, 0, 0), V3(1, 1, 0), V3(2, 0, 0)}, 1.0, yaw);
  CHECK(w.phases.size() == 2);
  for (int i = 0; i <= 100; ++i) CHECK(w(w.endTime() * i / 100).yaw == 0.3);
}

TEST_CASE("hover holds its pose", "[trajectory]") {
  HoverTrajectory<double> h;
  h.position = V3(1, 2, 3);
  h.yaw = 0.4;
  const LeaderTrajectory<double> any = h;
  const auto s = evaluate(any, 17.0);
  CHECK(s.position == V3(1, 2, 3));
  CHECK(s.velocity == V3::Zero());
  CHECK(s.yaw == 0.4);
}

TEST_CASE("formation (eq. 3): the offset rotates with the leader's yaw", "[formation]") {
  LeaderSample<double> leader;
  leader.position = V3(1, 1, 5);
  leader.yaw = M_PI / 2;
  const auto f = followerReference(leader, V3(2, 0, 0));
  CHECK((f.translation.position - V3(1, 3, 5)).norm() < 1e-12);
  const auto g = followerReference(leader, V3(0, 0, -2));
  CHECK((g.translation.position - V3(1, 1, 3)).norm() < 1e-12);
  CHECK(f.yaw == leader.yaw);
}

TEST_CASE("formation (eq. 3): follower velocity and acceleration match finite differences", "[formation]") {
  SpiralTrajectory<double> sp;
  sp.yaw_offset = M_PI / 2;
  const V3 delta(2, 1, -1);
  const auto inspection = HarmonicTrajectory<double>::inspectionPath();
  const double h = 1e-5;
  for (double t : {0.5, 4.0, 13.3}) {
    for (int which = 0; which < 2; ++which) {
      auto leader = [&](double tt) { return which == 0 ? sp(tt) : inspection(tt); };
      const auto f = followerReference(leader(t), delta);
      const auto fp = followerReference(leader(t + h), delta), fm = followerReference(leader(t - h), delta);
      const V3 v_fd = (fp.translation.position - fm.translation.position) / (2 * h);
      const V3 a_fd = (fp.translation.velocity - fm.translation.velocity) / (2 * h);
      CHECK((f.translation.velocity - v_fd).norm() < 1e-6);
      CHECK((f.translation.acceleration - a_fd).norm() < 1e-5);
    }
  }
}
