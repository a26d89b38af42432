// Quadrotor model (eq. 2), integrators, converter (eq. 19).
#include <catch2/catch.hpp>

#include <formation/converter.hpp>
#include <formation/quadrotor.hpp>
#include <formation/random.hpp>
#include <formation/wind.hpp>

using namespace formation;
using V3 = Vec3<double>;

TEST_CASE("sg saturates outside the boundary layer and is linear inside", "[types]") {
  CHECK(sg(0.2, 0.05) == 1.0);
  CHECK(sg(-3.0, 0.05) == -1.0);
  CHECK(sg(0.025, 0.05) == Approx(0.5));
  CHECK(sg(-0.01, 0.05) == Approx(-0.2));
  CHECK(sg(0.05, 0.05) == Approx(1.0));
  CHECK(sg(0.0, 0.05) == 0.0);
  const V3 v = sg(V3(0.1, -0.02, 0.0), 0.05);
  CHECK(v.x() == 1.0);
  CHECK(v.y() == Approx(-0.4));
  CHECK(v.z() == 0.0);
}

TEST_CASE("wrapAngle maps to the half-open interval from -pi to pi", "[types]") {
  CHECK(wrapAngle(3 * M_PI) == Approx(M_PI));
  CHECK(wrapAngle(-M_PI) == Approx(M_PI));
  CHECK(wrapAngle(0.5 + 4 * M_PI) == Approx(0.5));
  CHECK(wrapAngle(-0.5 - 2 * M_PI) == Approx(-0.5));
}

TEST_CASE("eq. 2 at hand-computed points", "[quadrotor]") {
  QuadrotorParams<double> p;  // Table 1
  // Level hover: thrust m g cancels gravity.
  CHECK(translationalAcceleration(p, V3::Zero(), p.mass * p.gravity, V3::Zero()).norm() < 1e-12);
  // Pitch 30 deg, yaw 0, thrust 10 N: x_dd = sin(30) 10/m, z_dd = cos(30) 10/m - g.
  const V3 a = translationalAcceleration(p, V3(0, M_PI / 6, 0), 10.0, V3(0.68, 0, 0));
  CHECK(a.x() == Approx(0.5 * 10 / 0.68 + 1.0));
  CHECK(a.y() == Approx(0.0).margin(1e-12));
  CHECK(a.z() == Approx(std::cos(M_PI / 6) * 10 / 0.68 - 9.81));
  // Roll 90 deg with yaw 0 points the thrust along -y.
  const V3 dir = thrustDirection(V3(M_PI / 2, 0, 0));
  CHECK(dir.y() == Approx(-1.0));
  // Rotational: gyroscopic coupling and torque.
  const V3 rates(1.0, 2.0, 3.0), tau(0.01, -0.02, 0.03);
  const V3 acc = rotationalAcceleration(p, rates, tau);
  CHECK(acc.x() == Approx((2.0 * 3.0 * (0.007 - 0.012) + 0.01) / 0.007));
  CHECK(acc.y() == Approx((1.0 * 3.0 * (0.012 - 0.007) - 0.02) / 0.007));
  CHECK(acc.z() == Approx((1.0 * 2.0 * 0.0 + 0.03) / 0.012));
}

TEST_CASE("RK4 is exact for free fall, Euler has its known first-order error", "[quadrotor]") {
  QuadrotorParams<double> p;
  for (Integrator integ : {Integrator::rk4, Integrator::euler}) {
    PlantOptions<double> opt;
    opt.integrator = integ;
    QuadrotorState<double> x;
    x.position = V3(0, 0, 100);
    x.velocity = V3(1, 0, 0);
    const double h = 0.01;
    const int n = 200;
    for (int k = 0; k < n; ++k)
      integratePlant(p, opt, x, QuadrotorInput<double>{}, V3::Zero(), NoWind<double>{}, k * h, h);
    const double T = n * h;
    CHECK(x.position.x() == Approx(T));
    if (integ == Integrator::rk4) {
      CHECK(x.position.z() == Approx(100 - 0.5 * 9.81 * T * T).epsilon(1e-12));
    } else {
      // Explicit Euler: z_n = z0 - g h^2 n (n - 1) / 2.
      CHECK(x.position.z() == Approx(100 - 0.5 * 9.81 * h * h * n * (n - 1)).epsilon(1e-12));
    }
    CHECK(x.velocity.z() == Approx(-9.81 * T));
  }
}

TEST_CASE("RK4 evaluates a time-varying wind at its stages (4th-order accurate)", "[quadrotor]") {
  QuadrotorParams<double> p;
  p.mass = 1.0;
  PlantOptions<double> opt;
  opt.attitude_coupling = AttitudeCoupling::commanded;
  WindComponent<double> sine;
  sine.type = WindType::sine;
  sine.amplitude = V3(1, 0, 0);
  sine.angular_frequency = 2.0;
  Wind<double> wind{{sine}};
  QuadrotorState<double> x;
  QuadrotorInput<double> u;
  u.thrust = p.gravity;  // hover thrust: only the wind moves it
  const double h = 0.01;
  for (int k = 0; k < 100; ++k) integratePlant(p, opt, x, u, V3::Zero(), wind, k * h, h);
  // x_dd = sin(2t): x(t) = t/2 - sin(2t)/4.
  CHECK(x.position.x() == Approx(0.5 - std::sin(2.0) / 4).epsilon(1e-9));
  CHECK(x.velocity.x() == Approx(0.5 - std::cos(2.0) / 2).epsilon(1e-9));
}

TEST_CASE("converter (eq. 19) at a hand-computed point", "[converter]") {
  // psi = 0, U = (1, 0, 0), g = 9.81, m = 2: theta = atan(1/9.81), phi = 0, ft = 2 * 9.81 / cos(theta).
  const auto c = convertToAttitude(2.0, 9.81, V3(1, 0, 0), 0.0);
  CHECK(c.status == ConverterStatus::ok);
  CHECK(c.theta == Approx(std::atan(1 / 9.81)));
  CHECK(c.phi == Approx(0.0).margin(1e-15));
  CHECK(c.thrust == Approx(2 * 9.81 / std::cos(std::atan(1 / 9.81))));
  // psi = pi/2, U = (0, 1, 0): along-heading demand -> pitch, as above.
  const auto d = convertToAttitude(1.0, 9.81, V3(0, 1, 0), M_PI / 2);
  CHECK(d.theta == Approx(std::atan(1 / 9.81)));
  CHECK(d.phi == Approx(0.0).margin(1e-12));
  // psi = 0, U = (0, 1, 0): roll negative (thrust towards +y needs phi < 0).
  const auto r = convertToAttitude(1.0, 9.81, V3(0, 1, 0), 0.0);
  CHECK(r.theta == Approx(0.0).margin(1e-15));
  CHECK(r.phi == Approx(std::atan(-1 / 9.81)));
}

TEST_CASE("converter outputs fed into eq. 2 reproduce the commanded U", "[converter]") {
  Random rng(42);
  QuadrotorParams<double> p;
  int negative_thrust_cases = 0;
  for (int i = 0; i < 2000; ++i) {
    const V3 U(rng.uniform(-15, 15), rng.uniform(-15, 15), rng.uniform(-30, 15));
    const double psi = rng.uniform(-M_PI, M_PI);
    const auto c = convertToAttitude(p.mass, p.gravity, U, psi);
    if (std::abs(U.z() + p.gravity) < 1e-6) continue;
    REQUIRE(c.status == ConverterStatus::ok);
    if (c.thrust < 0) ++negative_thrust_cases;
    const V3 a = translationalAcceleration(p, V3(c.phi, c.theta, c.psi), c.thrust, V3::Zero());
    CHECK((a - U).norm() < 1e-9 * (1 + U.norm()));
  }
  CHECK(negative_thrust_cases > 100);  // uz + g < 0 was exercised too
}

TEST_CASE("converter reports uz + g = 0 instead of dividing by it", "[converter]") {
  const auto c = convertToAttitude(1.0, 9.81, V3(2, 0, -9.81), 0.0);
  CHECK(c.status == ConverterStatus::vertical_singular);
  CHECK(std::isfinite(c.theta));
  CHECK(std::isfinite(c.phi));
  CHECK(c.thrust == 0.0);
  CHECK(c.theta == Approx(M_PI / 2));
}

TEST_CASE("every wind shape at known times", "[wind]") {
  const V3 A(1, 2, 3);
  WindComponent<double> w;
  w.amplitude = A;

  w.type = WindType::constant;
  CHECK(w(-5.0) == A);

  w.type = WindType::step;
  w.start = 5.0;
  CHECK(w(4.999) == V3::Zero());
  CHECK(w(5.0) == A);
  CHECK(w(100.0) == A);

  w.type = WindType::rectangle;
  w.start = 10.0;
  w.duration = 10.0;
  CHECK(w(9.99) == V3::Zero());
  CHECK(w(10.0) == A);
  CHECK(w(19.99) == A);
  CHECK(w(20.0) == V3::Zero());

  w.type = WindType::one_minus_cosine;
  w.start = 2.0;
  w.duration = 4.0;
  w.wavelength = GustWavelength::full;
  CHECK(w(1.0) == V3::Zero());
  CHECK((w(2.0) - V3::Zero()).norm() < 1e-15);
  CHECK((w(3.0) - 0.5 * A).norm() < 1e-12);  // quarter: A/2 (1 - cos(pi/2))
  CHECK((w(4.0) - A).norm() < 1e-12);        // peak at half the duration
  CHECK(w(6.0).norm() < 1e-12);
  CHECK(w(7.0) == V3::Zero());
  w.wavelength = GustWavelength::half;
  CHECK((w(4.0) - 0.5 * A).norm() < 1e-12);
  CHECK((w(6.0) - A).norm() < 1e-12);
  CHECK(w(50.0) == A);  // holds A after the ramp

  w.type = WindType::sine;
  w.amplitude = V3(4, -3, 3);
  w.angular_frequency = M_PI / 3;
  w.phase = 0.0;
  CHECK((w(1.5) - V3(4, -3, 3)).norm() < 1e-12);  // sin(pi/2) = 1
  CHECK(w(3.0).norm() < 1e-12);

  // The sum: the authors' Scenario 1 wind at t = 12 s.
  Wind<double> sum;
  auto add_step = [&](V3 a, double t0) {
    WindComponent<double> c;
    c.type = WindType::step;
    c.amplitude = a;
    c.start = t0;
    sum.components.push_back(c);
  };
  add_step(V3(10, 15, 5), 5);
  add_step(V3(5, -5, 6), 10);
  add_step(V3(-4, -9, -5), 15);
  WindComponent<double> s1, s2;
  s1.type = s2.type = WindType::sine;
  s1.amplitude = V3(4, -3, 3);
  s1.angular_frequency = M_PI / 3;
  s2.amplitude = V3(-3, 2, 1);
  s2.angular_frequency = 2 * M_PI / 3;
  sum.components.push_back(s1);
  sum.components.push_back(s2);
  const double t = 12.0;
  const V3 expected = V3(15, 10, 11) + V3(4, -3, 3) * std::sin(M_PI * t / 3) + V3(-3, 2, 1) * std::sin(2 * M_PI * t / 3);
  CHECK((sum(t) - expected).norm() < 1e-12);
  sum.scale(2.0);
  CHECK((sum(t) - 2 * expected).norm() < 1e-12);
}

TEST_CASE("converter propagates a non-finite U as NaN and says so", "[converter]") {
  const auto c = convertToAttitude(1.0, 9.81, V3(std::nan(""), 0, 0), 0.0);
  CHECK(c.status == ConverterStatus::non_finite_input);
  CHECK(std::isnan(c.thrust));
  CHECK(std::isnan(c.theta));
  const auto d = convertToAttitude(1.0, 9.81, V3(0, 0, 1), std::numeric_limits<double>::infinity());
  CHECK(d.status == ConverterStatus::non_finite_input);
}
