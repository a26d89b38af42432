// A rotor that gives only part of its thrust (include/formation/rotors.hpp `efficiency`): the
// forward map by hand, the plant's realised wrench with a weak rotor, healthy rotors unchanged
// to the bit, and the check of the values.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <string>

#include <formation/formation.hpp>
#include <formation/validate.hpp>

using namespace formation;
using V3 = Vec3<double>;
using V4 = Vec4<double>;

TEST_CASE("rotor fault: a rotor at 60 % gives 60 % of its thrust in the forward map", "[rotors][faults]") {
  RotorParams<double> healthy, weak;
  weak.efficiency = V4(0.6, 1, 1, 1);
  const double l = healthy.arm_length, c = healthy.yawCoefficient();
  // Rotor 0 alone (front, (l, 0), spin +): thrust 0.6 N of 1 N, and 60 % of its torques.
  const V4 w0 = weak.wrench(V4(1, 0, 0, 0)), h0 = healthy.wrench(V4(1, 0, 0, 0));
  CHECK(w0[0] == 0.6);
  CHECK(w0[2] == Approx(-0.6 * l).epsilon(1e-15));
  CHECK(w0[3] == Approx(0.6 * c).epsilon(1e-15));
  CHECK((w0 - 0.6 * h0).norm() < 1e-15);
  // The other rotors are untouched.
  CHECK(weak.wrench(V4(0, 1, 1, 1)) == healthy.wrench(V4(0, 1, 1, 1)));
  // All four at 1 N: ft 3.6 N; the back rotor now pitches the nose down, 0.4 l N m, and the yaw
  // reaction no longer cancels: c (0.6 - 1 + 1 - 1) = -0.4 c.
  const V4 all = weak.wrench(V4(1, 1, 1, 1));
  CHECK(all[0] == Approx(3.6).epsilon(1e-15));
  CHECK(all[1] == Approx(0.0).margin(1e-15));
  CHECK(all[2] == Approx(0.4 * l).epsilon(1e-12));
  CHECK(all[3] == Approx(-0.4 * c).epsilon(1e-12));
  // Healthy rotors: the wrench of the mixer's thrusts is the command.
  bool saturated = false;
  const V4 f = healthy.mix(7.0, V3(0.01, -0.02, 0.003), saturated);
  REQUIRE_FALSE(saturated);
  const V4 w = healthy.wrench(f);
  CHECK(w[0] == Approx(7.0).epsilon(1e-14));
  CHECK(w[1] == Approx(0.01).epsilon(1e-12));
}

TEST_CASE("rotor fault: the plant realises the weak rotor's wrench, and efficiency 1 the healthy one's bits",
          "[rotors][faults][physical]") {
  QuadrotorParams<double> v;
  PlantOptions<double> o;
  o.has_rotors = true;
  const double h = 0.001, T = 4 * 0.25 * v.mass * v.gravity;
  auto substep = [&](const V4& efficiency, QuadrotorInput<double>& u, QuadrotorState<double>& x) {
    PlantOptions<double> oo = o;
    oo.rotors.efficiency = efficiency;
    PlantData<double> pd;
    x = QuadrotorState<double>();
    x.position = V3(0, 0, 100);
    resetPlantData(pd, v, oo, Wind<double>{}, SensorParams<double>{}, h, x, 1);
    u = QuadrotorInput<double>();
    u.thrust = T;
    physicalPlantSubstep(v, oo, Wind<double>{}, pd, x, u, V3::Zero(), NoWind<double>{}, 0.0, h, true);
  };
  QuadrotorInput<double> u_weak, u_healthy, u_one;
  QuadrotorState<double> x_weak, x_healthy, x_one;
  substep(V4(0.6, 1, 1, 1), u_weak, x_weak);
  substep(V4::Ones(), u_healthy, x_healthy);
  // The realised thrust: (0.6 + 3) / 4 of the command; a pitch torque 0.1 l T.
  CHECK(u_weak.thrust == Approx(0.9 * T).epsilon(1e-14));
  CHECK(u_weak.torque.y() == Approx(0.1 * v.arm_length * T).epsilon(1e-12));
  CHECK(u_healthy.thrust == Approx(T).epsilon(1e-14));
  CHECK(x_weak.velocity.z() < x_healthy.velocity.z());
  // The default (no field set) and an explicit 1: the same bits.
  PlantOptions<double> dflt;
  CHECK(dflt.rotors.efficiency == V4::Ones());
  substep(dflt.rotors.efficiency, u_one, x_one);
  CHECK(u_one.thrust == u_healthy.thrust);
  CHECK(u_one.torque == u_healthy.torque);
  CHECK(x_one.position == x_healthy.position);
  CHECK(x_one.velocity == x_healthy.velocity);
}

TEST_CASE("rotor fault: each efficiency is checked in [0, 1]", "[rotors][faults][validate]") {
  RotorParams<double> r;
  CHECK(validateRotors(r).ok());
  r.efficiency = V4(1, 0, 1, 1);  // a rotor stopped: valid
  CHECK(validateRotors(r).ok());
  char buf[256];
  for (double bad : {1.2, -0.1, std::numeric_limits<double>::quiet_NaN()}) {
    r.efficiency = V4(1, 1, bad, 1);
    const ParamError e = validateRotors(r);
    REQUIRE_FALSE(e.ok());
    formatParamError(e, buf, sizeof buf);
    CHECK(std::string(buf).rfind("plant.rotors.efficiency: expected 4 numbers in [0, 1] (the fraction of each rotor's thrust), got ", 0) == 0);
  }
}
