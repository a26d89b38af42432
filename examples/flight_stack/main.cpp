// A flight stack's main loop around formation's controller, in float, without exceptions or
// RTTI: rbf_bsmc_robust (the paper's BSMC position loop with the robust RBF estimate) and the
// saturation-aware attitude loop, at the two rates of a flight controller:
//
//   estimator output --> positionControl  (100 Hz) --> AttitudeSetpoint
//   estimator output --> attitudeControl  (500 Hz) --> thrust [N] and body torques [N m]
//                    --> the "mixer": here the library's vehicle, a stand-in for the control
//                        allocator, the ESCs and the airframe (rotors with lag, drag, a 15 %
//                        heavier airframe than the controller knows, noisy 10 ms old sensors,
//                        a 1-cosine force gust and a steady wind on the drag)
//
// Between the position law and the converter, positionControl runs the safety filter
// (safety_filter.hpp): the command stays clear of 8 other vehicles (here hovering on a ring
// outside the path; a stack gives what its neighbours last broadcast) and 6 columns of a
// structure around the path, all within the filter's horizon at some point of the flight.
//
// It prints the tracking error of the true vehicle against the trajectory setpoint and exits
// 1 when the error after settling is past the limits below (README.md says why those), 3 when
// anything allocates on the heap after setup. The same source runs on a host and on a
// Cortex-M7 (scripts/cortex_m7.sh); board.hpp is all it asks of the machine.
//
// Frames are the library's: world x, y, z with z up; body x forward, y left, z up (a PX4 or
// ROS 2 stack converts from NED / FRD at the boundary: README.md).
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include <formation/controller.hpp>
#include <formation/robust_rbf.hpp>
#include <formation/safety_filter.hpp>
#include <formation/vehicle.hpp>

#include "board.hpp"

using namespace formation;

namespace {

using Scalar = float;
using Controller = RbfBsmcRobustController<Scalar>;
using V3 = Vec3<Scalar>;

// ---- rates, flight, limits -------------------------------------------------------------------
constexpr Scalar kPositionPeriod = Scalar(0.01);  // 100 Hz
constexpr int kAttitudePerPosition = 5;           // 500 Hz
constexpr Scalar kDuration = 20;                  // s
constexpr Scalar kSettle = 3;                     // s: the error counts from here on
constexpr double kRmsLimit = 0.04;                // m, RMS of |e| after kSettle (README.md)
constexpr double kMaxLimit = 0.10;                // m, max of |e| after kSettle (README.md)
constexpr int kLogEvery = 100;                    // position updates between log records (1 s)

// ---- a line of output without printf (no heap, the same digits on every C library) ----------
class Line {
 public:
  Line& str(const char* s) {
    while (*s && n_ < kSize - 2) buf_[n_++] = *s++;
    return *this;
  }
  Line& integer(long long v) {
    if (v < 0) str("-");
    return unsignedInteger(v < 0 ? 0 - static_cast<std::uint64_t>(v) : static_cast<std::uint64_t>(v));
  }
  Line& unsignedInteger(std::uint64_t v) {
    char d[24];
    int k = 0;
    do {
      d[k++] = static_cast<char>('0' + v % 10);
      v /= 10;
    } while (v > 0);
    while (k > 0 && n_ < kSize - 2) buf_[n_++] = d[--k];
    return *this;
  }
  /// x rounded to `decimals` places (half away from zero), from its exact double value.
  Line& fixed(double x, int decimals) {
    if (!std::isfinite(x)) return str("nan");
    long long scale = 1;
    for (int k = 0; k < decimals; ++k) scale *= 10;
    const bool negative = x < 0;
    if ((negative ? -x : x) * static_cast<double>(scale) >= 9e18) return str(negative ? "-huge" : "huge");
    const auto q = static_cast<long long>((negative ? -x : x) * static_cast<double>(scale) + 0.5);
    if (negative && q != 0) str("-");
    integer(q / scale);
    if (decimals > 0) {
      str(".");
      long long frac = q % scale;
      for (long long p = scale / 10; p > 0; p /= 10) {
        if (n_ < kSize - 2) buf_[n_++] = static_cast<char>('0' + frac / p);
        frac %= p;
      }
    }
    return *this;
  }
  Line& hex(std::uint64_t v) {
    for (int k = 15; k >= 0; --k) {
      const int nibble = static_cast<int>((v >> (4 * k)) & 0xF);
      if (n_ < kSize - 2) buf_[n_++] = static_cast<char>(nibble < 10 ? '0' + nibble : 'a' + nibble - 10);
    }
    return *this;
  }
  void print() {
    buf_[n_++] = '\n';
    buf_[n_] = '\0';
    board::write(buf_);
    n_ = 0;
  }

 private:
  static constexpr int kSize = 200;
  char buf_[kSize] = {};
  int n_ = 0;
};

/// FNV-1a over the bits of floats: equal hashes, equal flights (to the bit).
struct BitHash {
  std::uint64_t h = 0xcbf29ce484222325ull;
  void add(float x) {
    std::uint32_t u;
    std::memcpy(&u, &x, sizeof u);
    for (int k = 0; k < 4; ++k) {
      h ^= (u >> (8 * k)) & 0xFF;
      h *= 0x100000001b3ull;
    }
  }
  void add(const V3& v) {
    for (int k = 0; k < 3; ++k) add(v[k]);
  }
};

// ---- the mission: what PX4 calls trajectory_setpoint ----------------------------------------
// The paper's Scenario 1 path: a climbing circle of 5 m radius around (0, 0, 5) m, one turn in
// 20 s (1.57 m/s), climbing at 0.5 m/s, the nose along the path; position, velocity,
// acceleration and yaw with its derivatives, analytically.
FollowerReference<Scalar> trajectorySetpoint(Scalar t) {
  constexpr Scalar r = 5, period = 20, climb = Scalar(0.5);
  const Scalar w = Scalar(2 * M_PI) / period;
  const Scalar a = w * t, c = std::cos(a), s = std::sin(a);
  FollowerReference<Scalar> ref;
  ref.translation.position = V3(r * c, r * s, 5 + climb * t);
  ref.translation.velocity = V3(-r * w * s, r * w * c, climb);
  ref.translation.acceleration = V3(-r * w * w * c, -r * w * w * s, 0);
  ref.yaw = a + Scalar(M_PI / 2);
  ref.yaw_rate = w;
  ref.yaw_acceleration = 0;
  return ref;
}

// ---- what the controller knows: the airframe's nominal model and its actuators --------------
RotorParams<Scalar> rotorParams() {  // RotorS's Hummingbird (config/realistic/)
  RotorParams<Scalar> r;
  r.configuration = RotorConfiguration::plus;
  r.thrust_coefficient = Scalar(8.54858e-6);
  r.torque_coefficient = Scalar(1.3677728e-7);
  r.max_thrust = Scalar(8.54858e-6 * 838.0 * 838.0);  // 6.0 N per rotor
  r.time_constant = Scalar(0.0125);
  r.arm_length = Scalar(0.17);
  return r;
}

QuadrotorParams<Scalar> nominalAirframe() {  // paper Table 1
  QuadrotorParams<Scalar> v;
  v.mass = Scalar(0.68);
  v.inertia = V3(Scalar(0.007), Scalar(0.007), Scalar(0.012));
  v.arm_length = Scalar(0.17);
  v.max_tilt = Scalar(M_PI / 4);  // PX4's MPC_TILTMAX_AIR default
  return v;
}

ControllerModel<Controller> makeControllerModel() {
  ControllerModel<Controller> cm;
  cm.vehicle = nominalAirframe();
  cm.attitude.design = AttitudeDesign::robust;  // bandwidth derived from the rate and the lags
  cm.dt = kPositionPeriod;
  cm.attitude_substeps = kAttitudePerPosition;
  cm.limits.has_rotors = true;  // the collective maximum and the torque authority
  cm.limits.rotors = rotorParams();
  cm.limits.actuator_time_constant = Scalar(0.0125);  // the motors' lag
  cm.limits.estimate_delay = Scalar(0.010);           // the state estimate's age
  cm.coupling = AttitudeCoupling::actual;
  // The position update uses the attitude the attitude loop saw last (a position module that
  // subscribes to the position estimate only); before the first attitude update, the attitude
  // given to makeControllerData.
  cm.position_attitude = AttitudeSource::attitude_loop;
  // The safety filter, its defaults (0.6 m between centres, 0.2 m from a column, 8 m/s^2 per
  // axis, a 3 m horizon) around the airframe's sphere of arm + rotor (0.27 m).
  cm.has_safety = true;
  cm.safety.vehicle_radius = Scalar(0.27);
  deriveDefaults(cm);  // w_att, the estimator's bandwidth, bound, leakage, boundary layer
  return cm;
}

// ---- the stand-in for everything below the controller: allocator, ESCs, airframe, sensors ---
VehicleModel<Scalar> makeStandInVehicle() {
  VehicleModel<Scalar> vm;
  vm.vehicle = nominalAirframe();
  vm.plant.rotational = RotationalModel::rigid_body;
  vm.plant.has_rotors = true;  // the mixer, per-rotor limits, the motors' lag
  vm.plant.rotors = rotorParams();
  vm.plant.drag = V3(Scalar(0.142), Scalar(0.142), Scalar(0.071));  // N s/m
  vm.plant.mass = Scalar(0.78);                                      // 15 % heavier than known
  vm.plant.inertia = V3(Scalar(0.0077), Scalar(0.0077), Scalar(0.0132));
  // A steady wind from 12 s on: 5 m/s of air through the drag (0.71 N).
  WindComponent<Scalar> wind;
  wind.kind = WindKind::velocity;
  wind.type = WindType::step;
  wind.start = 12;
  wind.amplitude = V3(4, -3, 0);
  vm.air.components.push_back(wind);
  // The estimate: 1 cm, 2 cm/s, 5 mrad, 0.02 rad/s (one standard deviation), 10 ms old.
  vm.sensors.position_noise = V3::Constant(Scalar(0.01));
  vm.sensors.velocity_noise = V3::Constant(Scalar(0.02));
  vm.sensors.euler_noise = V3::Constant(Scalar(0.005));
  vm.sensors.rate_noise = V3::Constant(Scalar(0.02));
  vm.sensors.delay = Scalar(0.010);
  vm.h = kPositionPeriod / Scalar(kAttitudePerPosition);
  vm.position_sample_substeps = kAttitudePerPosition;  // position and velocity at 100 Hz
  return vm;
}

/// The force gust [N]: a full-wavelength 1-cosine of 2.7 N peak over 2 s from 7 s.
Wind<Scalar> makeGust() {
  WindComponent<Scalar> gust;
  gust.type = WindType::one_minus_cosine;
  gust.start = 7;
  gust.duration = 2;
  gust.amplitude = V3(Scalar(1.5), Scalar(2.0), Scalar(-1.0));
  Wind<Scalar> w;
  w.components.push_back(gust);
  return w;
}

// ---- what the safety filter keeps clear of ----------------------------------------------------
// 8 vehicles hovering on a ring of 7 m radius (2 m outside the path), one every 45 degrees, at
// the heights the path climbs through; a stack fills these from its neighbours' broadcasts.
void neighbourRing(SafetyAgent<Scalar> (&out)[8]) {
  for (int k = 0; k < 8; ++k) {
    const Scalar a = Scalar(2 * M_PI) * Scalar(k) / 8;
    out[k].position = V3(7 * std::cos(a), 7 * std::sin(a), Scalar(5.5) + Scalar(1.25) * Scalar(k));
  }
}

// 6 columns of 0.6 m x 0.6 m, 20 m high, centred 8 m from the path's axis between the
// neighbours (2.7 m from the path at their nearest).
void columns(AxisBox<Scalar> (&out)[6]) {
  for (int k = 0; k < 6; ++k) {
    const Scalar a = Scalar(2 * M_PI) * (Scalar(k) + Scalar(0.5)) / 6;
    const V3 c(8 * std::cos(a), 8 * std::sin(a), 10);
    out[k].min = c - V3(Scalar(0.3), Scalar(0.3), 10);
    out[k].max = c + V3(Scalar(0.3), Scalar(0.3), 10);
  }
}

struct LogRecord {
  Scalar t, error, ex, ey, ez, thrust, tilt, d_hat;
};

bool parseSeed(const char* s, std::uint64_t& out) {
  if (!*s) return false;
  std::uint64_t v = 0;
  for (; *s; ++s) {
    if (*s < '0' || *s > '9') return false;
    const std::uint64_t d = static_cast<std::uint64_t>(*s - '0');
    if (v > (UINT64_MAX - d) / 10) return false;
    v = v * 10 + d;
  }
  out = v;
  return true;
}

void timed(board::CallTiming& timing, std::uint32_t start) {
  const std::uint32_t dt = board::ticks() - start;
  timing.total_ticks += dt;
  if (dt > timing.max_ticks) timing.max_ticks = dt;
  ++timing.calls;
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t seed = 1;
  bool check_heap_trap = false;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--seed") == 0) {  // the value named in the error, not the option
      if (i + 1 < argc && parseSeed(argv[i + 1], seed)) {
        ++i;
        continue;
      }
      Line().str("flight_stack: error: --seed: expected an integer in [0, 2^64 - 1], got ")
          .str(i + 1 < argc ? "'" : "nothing")
          .str(i + 1 < argc ? argv[i + 1] : "")
          .str(i + 1 < argc ? "'" : "")
          .print();
      board::exit(2);
    }
    if (std::strcmp(argv[i], "--check-heap-trap") == 0) {
      check_heap_trap = true;
      continue;
    }
    Line().str("flight_stack: error: usage: flight_stack [--seed N] [--check-heap-trap], N an integer in [0, 2^64 - 1]; got '")
        .str(argv[i])
        .str("'")
        .print();
    board::exit(2);
  }

  // ---- setup (allocates: the RBF weights, the sensors' delay line, the wind's components) ----
  const ControllerModel<Controller> cm = makeControllerModel();
  const VehicleModel<Scalar> vm = makeStandInVehicle();
  const Wind<Scalar> gust = makeGust();
  QuadrotorState<Scalar> start;  // hovering, nose along the path, 1.5 m from the first setpoint
  start.position = V3(4, -1, Scalar(4.5));
  start.euler = V3(0, 0, Scalar(M_PI / 2));
  VehicleData<Scalar> vd = makeVehicleData(vm, start, seed);
  // The controller starts from the estimate at arming (its attitude stands for the attitude
  // loop's until the first attitude update).
  ControllerData<Controller> cd = makeControllerData(cm, seed, measure(vm, vd));
  static SafetyAgent<Scalar> neighbours[8];
  static AxisBox<Scalar> obstacles[6];
  neighbourRing(neighbours);
  columns(obstacles);
  const SafetyScene<Scalar> scene{ConstSpan<SafetyAgent<Scalar>>(neighbours), ConstSpan<AxisBox<Scalar>>(obstacles)};
  static LogRecord flight_log[64];
  const int steps = static_cast<int>(kDuration / kPositionPeriod + Scalar(0.5));
  const int log_capacity = static_cast<int>(sizeof flight_log / sizeof flight_log[0]);
  if (steps / kLogEvery + 1 > log_capacity) {
    Line().str("flight_stack: error: the flight needs ").integer(steps / kLogEvery + 1).str(" log records, the log holds ")
        .integer(log_capacity).print();
    board::exit(2);
  }

  Line().str("flight_stack: rbf_bsmc_robust in float, position 100 Hz, attitude 500 Hz, seed ").unsignedInteger(seed).print();
  Line().str("flight_stack: attitude bandwidth ").fixed(cm.attitude.bandwidth, 3)
      .str(" rad/s, estimator bandwidth ").fixed(cm.position.estimator.bandwidth, 3)
      .str(" rad/s, boundary layer ").fixed(cm.position.estimator.boundary_layer, 4).str(" m/s").print();
  board::setupDone();
  if (check_heap_trap) {  // one allocation after setup: the board must stop here with status 3
    void* volatile p = std::malloc(64);
    Line().str("flight_stack: error: the heap trap did not fire").print();
    std::free(p);
    board::exit(4);
  }

  // ---- the flight --------------------------------------------------------------------------
  board::CallTiming t_position, t_attitude, t_vehicle;
  BitHash hash;
  double sum_e2 = 0, max_e = 0;
  long settled = 0, tilt_limited = 0, rotor_saturated = 0, singular = 0;
  int logged = 0;
  bool finite = true;
  const Scalar h = cm.substep();
  for (int n = 0; n < steps && finite; ++n) {
    const Scalar t = Scalar(n) * kPositionPeriod;
    const FollowerReference<Scalar> setpoint = trajectorySetpoint(t);

    // The truth against the setpoint, before the update (the vehicle's true state is the
    // stand-in's: a flight stack never sees it).
    const V3 e = vd.state.position - setpoint.translation.position;
    const double err = static_cast<double>(e.norm());
    if (t >= kSettle) {
      sum_e2 += err * err;
      max_e = err > max_e ? err : max_e;
      ++settled;
    }

    // 1. The estimator's output for this position update (PX4: vehicle_local_position with
    //    vehicle_attitude and vehicle_angular_velocity; ROS 2: an odometry message).
    const QuadrotorState<Scalar>& estimate = measure(vm, vd);

    // 2. The position update, 100 Hz (PX4: mc_pos_control's Run()): the trajectory setpoint in,
    //    an attitude and thrust setpoint out (PX4: vehicle_attitude_setpoint).
    std::uint32_t t0 = board::startTicks();
    //    The safety filter sits inside, between the law and the converter.
    const AttitudeSetpoint<Scalar> sp = positionControl(cm, cd, estimate, setpoint, t, scene);
    timed(t_position, t0);
    tilt_limited += sp.tilt_limited;
    singular += sp.converter != ConverterStatus::ok;

    // 3. Five attitude updates, 500 Hz (PX4: mc_att_control and mc_rate_control), each on the
    //    newest attitude estimate, each followed by the allocator and the motors.
    for (int k = 0; k < kAttitudePerPosition; ++k) {
      const Scalar tk = t + h * Scalar(k);
      const QuadrotorState<Scalar>& attitude = k == 0 ? estimate : measure(vm, vd);
      t0 = board::startTicks();
      const QuadrotorInput<Scalar> u = attitudeControl(cm, cd, attitude, tk);
      timed(t_attitude, t0);
      // The "mixer": thrust and torques to the rotors (PX4: vehicle_thrust_setpoint and
      // vehicle_torque_setpoint to control_allocator), then the airframe over 2 ms.
      t0 = board::startTicks();
      const VehicleReport r = vehicleStep(vm, vd, u, gust, tk);
      timed(t_vehicle, t0);
      rotor_saturated += r.rotor_saturated;
      finite = finite && r.finite;
      // The thrust the rotors gave (ESC telemetry, the allocator's achieved thrust), for the
      // estimator's feedback at the next position update.
      setAppliedThrust(cd, vd.input.thrust);
    }
    hash.add(vd.state.position);
    hash.add(vd.state.velocity);
    hash.add(vd.state.euler);
    hash.add(vd.state.euler_rate);
    hash.add(sp.thrust);
    hash.add(sp.phi);
    hash.add(sp.theta);

    if (n % kLogEvery == 0) {
      const V3 z = thrustDirection(vd.state.euler);
      flight_log[logged++] = {t, static_cast<Scalar>(err), e.x(), e.y(), e.z(), sp.thrust,
                       std::acos(std::min(Scalar(1), z.z())), cd.position_output.D_hat.norm()};
    }
  }

  // ---- the report ----------------------------------------------------------------------------
  for (int i = 0; i < logged; ++i) {
    const LogRecord& r = flight_log[i];
    Line().str("t=").fixed(r.t, 2).str(" s  |e|=").fixed(r.error, 4).str(" m  e=(").fixed(r.ex, 4).str(", ")
        .fixed(r.ey, 4).str(", ").fixed(r.ez, 4).str(")  thrust=").fixed(r.thrust, 3).str(" N  tilt=")
        .fixed(r.tilt * Scalar(180 / M_PI), 2).str(" deg  |D_hat|=").fixed(r.d_hat, 3).str(" m/s^2").print();
  }
  const double rms = settled > 0 ? std::sqrt(sum_e2 / static_cast<double>(settled)) : 0.0;
  const double final_error = static_cast<double>((vd.state.position - trajectorySetpoint(kDuration).translation.position).norm());
  Line().str("flight_stack: position updates ").integer(t_position.calls).str(", attitude updates ").integer(t_attitude.calls)
      .str(", tilt-limited ").integer(tilt_limited).str(", rotor-saturated substeps ").integer(rotor_saturated)
      .str(", singular ").integer(singular).str(", safety-active ").integer(cd.safety.active_calls)
      .str(", safety-infeasible ").integer(cd.safety.infeasible_calls).print();
  board::reportTiming(t_position, t_attitude, t_vehicle);
  const bool pass = finite && settled > 0 && rms <= kRmsLimit && max_e <= kMaxLimit;
  Line().str("flight_stack: result rms_error_m=").fixed(rms, 6).str(" max_error_m=").fixed(max_e, 6)
      .str(" final_error_m=").fixed(final_error, 6).str(" limit_rms_m=").fixed(kRmsLimit, 2)
      .str(" limit_max_m=").fixed(kMaxLimit, 2).str(" state_hash=").hex(hash.h)
      .str(pass ? " status=pass" : " status=fail").print();
  board::exit(pass ? 0 : 1);
}
