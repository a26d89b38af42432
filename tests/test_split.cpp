// The controller apart from the vehicle (controller.hpp, vehicle.hpp): each half on its own
// (known values, invariants), the registry, and the canonical loop of the two halves against
// closed_loop.hpp's `step`, bit for bit, on every scenario file of config/.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>

#include <formation/formation.hpp>

#include "all_features.hpp"
#include "canonical_loop.hpp"
#include "same_bits.hpp"
#include "step_before_split.hpp"

using namespace formation;
using V3 = Vec3<double>;
using formation::testing::sameBits;

// ---- the vehicle ------------------------------------------------------------------------------

TEST_CASE("vehicleStep: hover thrust holds the vehicle, zero thrust is free fall", "[split][vehicle]") {
  VehicleModel<double> vm;
  vm.h = 0.002;
  QuadrotorState<double> x0;
  x0.position = V3(1, 2, 10);
  auto vd = makeVehicleData(vm, x0, 1);
  QuadrotorInput<double> hover;
  hover.thrust = vm.vehicle.mass * vm.vehicle.gravity;
  for (int k = 0; k < 500; ++k) vehicleStep(vm, vd, hover, NoWind<double>{}, k * vm.h);
  CHECK(vd.state.position.isApprox(x0.position, 1e-12));
  CHECK(vd.state.velocity.norm() < 1e-12);
  CHECK(vd.substep == 500);
  // Free fall for 1 s: z = z0 - g t^2 / 2 (RK4 is exact on a quadratic).
  auto fall = makeVehicleData(vm, x0, 1);
  for (int k = 0; k < 500; ++k) vehicleStep(vm, fall, QuadrotorInput<double>{}, NoWind<double>{}, k * vm.h);
  CHECK(fall.state.position.z() == Approx(10 - 0.5 * 9.81 * 1.0).epsilon(1e-12));
  CHECK(fall.state.velocity.z() == Approx(-9.81).epsilon(1e-12));
}

TEST_CASE("vehicleStep: thrust limits, the disturbance it reports, the ground", "[split][vehicle]") {
  VehicleModel<double> vm;
  vm.plant.limit_thrust = true;
  vm.plant.thrust_min = 0;
  vm.plant.thrust_max = 10;
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, 0.001);
  vm.ground.enabled = true;
  auto vd = makeVehicleData(vm, x0, 1);
  QuadrotorInput<double> u;
  u.thrust = 25;  // above the limit: clamped to 10 N
  WindComponent<double> c;
  c.type = WindType::constant;
  c.amplitude = V3(1, -2, 0.5);
  const Wind<double> wind{{c}};
  VehicleReport r = vehicleStep(vm, vd, u, wind, 0.0);
  CHECK(r.thrust_limited);
  CHECK(vd.input.thrust == 10);
  CHECK(vd.disturbance == V3(1, -2, 0.5));  // eq. 2 without drag: the force wind at t
  CHECK_FALSE(r.ground_contact);
  // Negative thrust is clamped to 0: the vehicle falls, and lands on the ground at 0.2 m/s.
  QuadrotorState<double> high;
  high.position = V3(0, 0, 0.002);
  high.velocity = V3(0, 0, -0.2);
  vd = makeVehicleData(vm, high, 1);
  u.thrust = -5;
  bool contact = false;
  for (int k = 0; k < 10 && !contact; ++k) {
    r = vehicleStep(vm, vd, u, NoWind<double>{}, k * vm.h);
    contact = r.ground_contact;
  }
  CHECK(contact);
  CHECK_FALSE(r.ground_crash);  // below plant.ground_crash_speed (1 m/s)
  CHECK(r.impact_speed == Approx(0.2).margin(0.1));
  CHECK(vd.state.position.z() == 0);
  CHECK(vd.state.velocity.norm() == 0);
  // With linear drag the disturbance is the force wind plus drag * (v_air - v).
  VehicleModel<double> dragged;
  dragged.plant.drag = V3(0.5, 0.5, 0.25);
  QuadrotorState<double> moving;
  moving.position = V3(0, 0, 5);
  moving.velocity = V3(2, 0, -1);
  auto md = makeVehicleData(dragged, moving, 1);
  vehicleStep(dragged, md, QuadrotorInput<double>{}, wind, 0.0);
  CHECK(md.disturbance.isApprox(V3(1 - 0.5 * 2, -2, 0.5 + 0.25 * 1), 1e-15));
}

TEST_CASE("vehicleStep: commanded coupling follows the commanded attitude", "[split][vehicle]") {
  VehicleModel<double> vm;
  vm.plant.attitude_coupling = AttitudeCoupling::commanded;
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, 5);
  auto vd = makeVehicleData(vm, x0, 1);
  // A commanded pitch theta with thrust m g / cos(theta): level flight accelerating at g tan(theta)
  // along x, whatever the (untouched, level) vehicle attitude.
  const double theta = 0.2;
  QuadrotorInput<double> u;
  u.thrust = vm.vehicle.mass * vm.vehicle.gravity / std::cos(theta);
  for (int k = 0; k < 100; ++k) vehicleStep(vm, vd, u, V3(0, theta, 0), NoWind<double>{}, k * vm.h);
  CHECK(vd.state.velocity.x() == Approx(9.81 * std::tan(theta) * 1.0).epsilon(1e-12));
  CHECK(std::abs(vd.state.velocity.z()) < 1e-12);
  CHECK(vd.state.euler.norm() == 0);
  // The overload without a commanded attitude takes the vehicle's own (level): no x motion.
  auto level = makeVehicleData(vm, x0, 1);
  for (int k = 0; k < 100; ++k) vehicleStep(vm, level, u, NoWind<double>{}, k * vm.h);
  CHECK(level.state.velocity.x() == 0);
}

TEST_CASE("measure: the true state without sensors; delay, noise and sampling with them", "[split][vehicle][sensors]") {
  VehicleModel<double> vm;
  vm.h = 0.002;
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, 10);
  auto vd = makeVehicleData(vm, x0, 1);
  CHECK(&measure(vm, vd) == &vd.state);  // exact sensing: the state itself

  // A 3-substep delay, no noise, position sampled every 2 substeps: in free fall, the measured
  // attitude-free part of the state is the true one 3 substeps old, refreshed every 2nd.
  vm.sensors.delay = 3 * vm.h;
  vm.position_sample_substeps = 2;
  vd = makeVehicleData(vm, x0, 1);
  std::vector<double> z_true;
  for (int k = 0; k < 12; ++k) {
    z_true.push_back(vd.state.position.z());
    const QuadrotorState<double>& y = measure(vm, vd);
    const int sampled = k - k % 2;                                   // last position sample
    const int old = std::max(0, sampled - 3);                        // 3 substeps before it
    CHECK(y.position.z() == z_true[static_cast<std::size_t>(old)]);
    CHECK(&measure(vm, vd) == &y);                                   // a second call: the same
    vehicleStep(vm, vd, QuadrotorInput<double>{}, NoWind<double>{}, k * vm.h);
  }

  // Noise: zero-mean with the stated deviation (2000 draws; 4.5 standard errors).
  VehicleModel<double> noisy;
  noisy.sensors.position_noise = V3::Constant(0.01);
  auto nd = makeVehicleData(noisy, x0, 3);
  double sum = 0, sum2 = 0;
  const int n = 2000;
  for (int k = 0; k < n; ++k) {
    const double e = measure(noisy, nd).position.x() - nd.state.position.x();
    sum += e;
    sum2 += e * e;
    vehicleStep(noisy, nd, QuadrotorInput<double>{9.81 * 0.68, V3::Zero()}, NoWind<double>{}, k * noisy.h);
  }
  CHECK(std::abs(sum / n) < 4.5 * 0.01 / std::sqrt(n));
  CHECK(std::sqrt(sum2 / n) == Approx(0.01).epsilon(0.1));
}

// ---- the controller ---------------------------------------------------------------------------

TEST_CASE("positionControl: at rest on the reference the setpoint is hover", "[split][controller]") {
  ControllerModel<Bsmcd> cm;
  auto cd = makeControllerData(cm, 1);
  QuadrotorState<double> y;
  y.position = V3(1, 2, 3);
  FollowerReference<double> ref;
  ref.translation.position = y.position;
  ref.yaw = 0.3;
  const AttitudeSetpoint<double> sp = positionControl(cm, cd, y, ref, 0.0);
  CHECK(sp.thrust == Approx(0.68 * 9.81).epsilon(1e-14));
  CHECK(sp.phi == 0);
  CHECK(sp.theta == 0);
  CHECK(sp.psi == 0.3);
  CHECK(sp.heading == 0.3);  // the paper's design converts at the reference heading
  CHECK(sp.converter == ConverterStatus::ok);
  CHECK_FALSE(sp.thrust_limited);
  // The attitude loop at rest on a level setpoint asks for no torque, and the thrust.
  const QuadrotorInput<double> u = attitudeControl(cm, cd, y, 0.0);
  CHECK(u.thrust == sp.thrust);
  CHECK(std::abs(u.torque.x()) < 1e-15);
  CHECK(std::abs(u.torque.y()) < 1e-15);
}

TEST_CASE("positionControl: thrust limits, the robust heading, the tilt limit", "[split][controller]") {
  ControllerModel<Bsmcd> cm;
  cm.limits.limit_thrust = true;
  cm.limits.thrust_max = 5;  // below the weight
  auto cd = makeControllerData(cm, 1);
  QuadrotorState<double> y;
  FollowerReference<double> ref;
  AttitudeSetpoint<double> sp = positionControl(cm, cd, y, ref, 0.0);
  CHECK(sp.thrust == 5);
  CHECK(sp.thrust_limited);
  // The robust design converts at the measured heading and tracks the reference's.
  cm.attitude.design = AttitudeDesign::robust;
  deriveDefaults(cm);
  cd = makeControllerData(cm, 1);
  y.euler.z() = 0.7;
  ref.yaw = -0.2;
  sp = positionControl(cm, cd, y, ref, 0.0);
  CHECK(sp.heading == 0.7);
  CHECK(sp.psi == -0.2);
  // AttitudeSource::attitude_loop: the heading of the last attitude update (here the initial
  // estimate's, 0.1), not the measured one given now.
  cm.position_attitude = AttitudeSource::attitude_loop;
  QuadrotorState<double> start;
  start.euler.z() = 0.1;
  cd = makeControllerData(cm, 1, start);
  sp = positionControl(cm, cd, y, ref, 0.0);
  CHECK(sp.heading == 0.1);
  attitudeControl(cm, cd, y, 0.0);  // sees 0.7
  sp = positionControl(cm, cd, y, ref, 0.01);
  CHECK(sp.heading == 0.7);
  // A tilt limit: a large horizontal demand is held to it.
  ControllerModel<Bsmcd> tilt;
  tilt.vehicle.max_tilt = 0.3;
  auto td = makeControllerData(tilt, 1);
  FollowerReference<double> far;
  far.translation.position = V3(100, 0, 0);
  sp = positionControl(tilt, td, QuadrotorState<double>{}, far, 0.0);
  CHECK(sp.tilt_limited);
  CHECK(std::acos(std::cos(sp.phi) * std::cos(sp.theta)) == Approx(0.3).epsilon(1e-12));
}

TEST_CASE("attitudeControl: the yaw reference is carried across the step, the filter steps", "[split][controller]") {
  ControllerModel<Bsmcd> cm;
  cm.attitude_substeps = 4;
  auto cd = makeControllerData(cm, 1);
  FollowerReference<double> ref;
  ref.yaw = 0.5;
  ref.yaw_rate = 0.2;
  ref.yaw_acceleration = -0.1;
  positionControl(cm, cd, QuadrotorState<double>{}, ref, 0.0);
  const double h = cm.substep();
  CHECK(h == 0.0025);
  for (int k = 0; k < 4; ++k) {
    attitudeControl(cm, cd, QuadrotorState<double>{}, k * h);
    const double tau = h * k;
    CHECK(cd.attitude_reference.angle.z() == 0.5 + 0.2 * tau + 0.5 * -0.1 * tau * tau);
    CHECK(cd.attitude_reference.rate.z() == 0.2 + -0.1 * tau);
  }
  CHECK(cd.attitude_updates == 4);
  positionControl(cm, cd, QuadrotorState<double>{}, ref, 0.01);
  CHECK(cd.attitude_updates == 0);
}

TEST_CASE("the estimator's feedback: the controller's own thrust, or the one set", "[split][controller]") {
  ControllerModel<Bsmcd> cm;
  auto cd = makeControllerData(cm, 1);
  FollowerReference<double> ref;
  QuadrotorState<double> y;
  positionControl(cm, cd, y, ref, 0.0);
  CHECK_FALSE(cd.position_input.applied_valid);  // nothing applied yet
  attitudeControl(cm, cd, y, 0.0);
  positionControl(cm, cd, y, ref, 0.01);
  // Level: the applied acceleration is thrust / m - g along z; by default the command's thrust.
  CHECK(cd.position_input.applied_valid);
  CHECK(cd.position_input.applied_acceleration.z() == Approx(0.0).margin(1e-14));
  attitudeControl(cm, cd, y, 0.01);
  setAppliedThrust(cd, 2 * 0.68 * 9.81);  // the vehicle gave twice the weight
  positionControl(cm, cd, y, ref, 0.02);
  CHECK(cd.position_input.applied_acceleration.z() == Approx(9.81).epsilon(1e-14));
}

TEST_CASE("the controller in float: a hover on the vehicle in float", "[split][float]") {
  ControllerModel<RbfBsmcRobustf> cm;
  cm.attitude.design = AttitudeDesign::robust;
  cm.attitude_substeps = 5;
  deriveDefaults(cm);
  VehicleModel<float> vm;
  vm.h = cm.substep();
  vm.position_sample_substeps = cm.attitude_substeps;
  QuadrotorState<float> x0;
  x0.position = Vec3<float>(0.5f, -0.5f, 4.5f);
  auto cd = makeControllerData(cm, 1, x0);
  auto vd = makeVehicleData(vm, x0, 1);
  FollowerReference<float> ref;
  ref.translation.position = Vec3<float>(0, 0, 5);
  for (int k = 0; k < 1000; ++k)
    testing::canonicalStep(cm, vm, cd, vd, ref, NoWind<float>{}, float(k) * cm.dt);
  CHECK((vd.state.position - ref.translation.position).norm() < 1e-3f);
}

// ---- the registry -----------------------------------------------------------------------------

TEST_CASE("the registry: six controllers, named once, the paper's four first", "[split][registry]") {
  std::vector<std::string> names;
  forEachController<double, LibraryControllers<double>>([&](auto tag) { names.emplace_back(decltype(tag)::type::name); });
  CHECK(names == std::vector<std::string>{"rbf_bsmc", "bsmc", "smc", "mpc", "rbf_bsmc_robust", "bsmc_dob"});
  CHECK(std::set<std::string>(names.begin(), names.end()).size() == names.size());
  CHECK(PaperControllers<double>::size == 4);
  std::string seen;
  CHECK(visitController<double>("bsmc_dob", [&](auto tag) { seen = decltype(tag)::type::name; }));
  CHECK(seen == "bsmc_dob");
  CHECK_FALSE(visitController<double>("pid", [&](auto) { seen = "?"; }));
  CHECK(seen == "bsmc_dob");
  CHECK(isController<double>("mpc"));
  CHECK_FALSE(isController<double, PaperControllers<double>>("rbf_bsmc_robust"));
  // A test build's controllers (registry.hpp) follow the library's: nothing else.
  CHECK(AllControllers<double>::size == LibraryControllers<double>::size + TestControllers<double>::size);
}

TEST_CASE("step's substep hook sees the vehicle at the end of every substep", "[split][compose]") {
  UavModel<Bsmcd> model;
  model.plant.attitude_substeps = 4;
  QuadrotorState<double> x0;
  x0.position = V3(0, 0, 5);
  auto data = makeUavData(model, x0, 1);
  auto plain = makeUavData(model, x0, 1);
  FollowerReference<double> ref;
  ref.translation.position = V3(1, 0, 5);
  std::vector<double> times;
  std::vector<double> xs;
  for (int k = 0; k < 3; ++k) {
    const double t = k * model.dt;
    step(model, data, ref, NoWind<double>{}, t, [&](const VehicleData<double>& vd, double t_end) {
      times.push_back(t_end);
      xs.push_back(vd.state.position.x());
    });
    step(model, plain, ref, NoWind<double>{}, t);
    CHECK(sameBits(data.state, plain.state));  // the hook changes nothing
    CHECK(xs.back() == data.state.position.x());  // the last substep's end is the step's end
  }
  REQUIRE(times.size() == 12);
  for (std::size_t j = 0; j < times.size(); ++j) {
    const std::size_t k = j / 4, i = j % 4;
    CHECK(times[j] == static_cast<double>(k) * 0.01 + 0.0025 * static_cast<double>(i + 1));
  }
  CHECK(xs[1] > xs[0]);  // moving towards x = 1 substep by substep
}
