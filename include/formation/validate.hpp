#pragma once
/// \file validate.hpp
/// Checks of the parameter structs a user fills by hand (QuadrotorParams, PlantOptions with
/// RotorParams and drag, SensorParams, AttitudeGains, the position controllers' Params, dt,
/// attitude_substeps, wind), the same rules formation_sim's scenario loader applies
/// (INTERFACES.md "Limits"), and checks of what is derived from them (the substep, the command
/// filter, the rotors' collective and yaw ratio, the Dryden filters, the drag's stability at the
/// substep, the sensor delay in substeps, the RBF width).
///
/// No exceptions, no RTTI, no allocation: every function returns a ParamError, empty
/// (`ok()`) when the struct is valid, else the first bad field: its key as in the scenario file
/// (`section` "." `key`, with `[index]` for a list entry, e.g. `plant.rotors.max_thrust`,
/// `wind[2].airspeed`), what was expected ("a number > 0", "an integer from 1 to 10000") and
/// the value found. formatParamError() writes the message `KEY: expected WHAT, got VALUE`.
/// step() itself checks nothing (its behaviour for valid input is unchanged): call
/// deriveDefaults(model), then validateModel(model) once after filling a model, before
/// makeUavData and step; validateModel refuses a model whose derived values were never filled.

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <limits>
#include <type_traits>

#include "formation/attitude_control.hpp"
#include "formation/fields.hpp"
#include "formation/closed_loop.hpp"
#include "formation/disturbance_observer.hpp"
#include "formation/downwash.hpp"
#include "formation/dryden.hpp"
#include "formation/ground.hpp"
#include "formation/quadrotor.hpp"
#include "formation/rbf_bsmc.hpp"
#include "formation/rbf_estimator.hpp"
#include "formation/robust_rbf.hpp"
#include "formation/rotors.hpp"
#include "formation/sensors.hpp"
#include "formation/smc_position.hpp"
#include "formation/wind.hpp"

namespace formation {

/// The first bad field of a struct, or nothing (ok()).
struct ParamError {
  const char* section = nullptr;  ///< "plant.rotors", "gains.rbf", "wind"; nullptr: a top-level key
  int index = -1;                 ///< the entry of a list section (wind[index]); -1: none
  const char* key = nullptr;      ///< "max_thrust"; nullptr: no error
  const char* expected = nullptr;  ///< "a number > 0", "an integer from 1 to 10000"
  double value = 0;                ///< the value found
  bool integer = false;            ///< the value is an integer (printed without a fraction)
  bool ok() const { return key == nullptr; }
  /// True when there is an error, as std::error_code: `if (const ParamError e = validateModel(m)) ...`.
  explicit operator bool() const { return key != nullptr; }
};

namespace rules {
/// The largest sensor delay in substeps (sensors.delay / (dt / attitude_substeps)).
inline constexpr long max_delay_substeps = 100000;

/// The stability limit of the plant's integrator on a real decaying mode x' = -r x: r h must
/// stay below it (RK4: the real-axis boundary of its stability region, 2.785; explicit Euler: 2).
inline constexpr double rk4_stability = 2.785;
inline constexpr double euler_stability = 2.0;
inline double stabilityLimit(Integrator i) {
  return i == Integrator::euler ? euler_stability : rk4_stability;
}

/// sensors.delay in substeps h: 0 for no delay; -1 when it is not a whole multiple (>= 1) of h
/// (within 1e-9 substeps, relative); the count otherwise (may exceed max_delay_substeps).
inline long delaySubsteps(double delay, double h) {
  if (!(delay > 0)) return 0;
  const double k = delay / h;
  if (!std::isfinite(k)) return -1;
  const double n = std::round(k);
  if (n < 1 || std::abs(k - n) > 1e-9 * std::max(1.0, k)) return -1;
  return n > 1e15 ? std::numeric_limits<long>::max() : static_cast<long>(n);
}
}  // namespace rules

namespace detail {
inline ParamError paramError(const char* section, const char* key, const char* expected,
                             double value, bool integer = false, int index = -1) {
  ParamError e;
  e.section = section;
  e.index = index;
  e.key = key;
  e.expected = expected;
  e.value = value;
  e.integer = integer;
  return e;
}
/// The first field of a table (fields.hpp) whose value breaks its rule, or ok(): a number or
/// each component of a 3-vector against its NumberRule, an integer against its IntegerRule
/// (checked as a 64-bit value); fields without a rule and those checked by hand are skipped.
template <class F, class M>
ParamError validateField(const char* section, const F& f, const M& value, int index) {
  using Rule = typename F::RuleType;
  if constexpr (std::is_same_v<Rule, IntegerRule>) {
    const long long v = static_cast<long long>(value);
    if (!f.rule(v))
      return paramError(section, f.key, f.expectedText(), static_cast<double>(v), true, index);
  } else if constexpr (std::is_same_v<Rule, NumberRule>) {
    if constexpr (IsFieldVector<M>::value) {
      for (int k = 0; k < 3; ++k) {
        const double v = static_cast<double>(value[k]);
        if (!f.rule(v)) return paramError(section, f.key, f.expectedText(), v, false, index);
      }
    } else {
      const double v = static_cast<double>(value);
      if (!f.rule(v)) return paramError(section, f.key, f.expectedText(), v, false, index);
    }
  }
  return {};
}
}  // namespace detail

/// Every field of `s`'s table (fields.hpp) against its rule, in table order: the first bad one
/// as `section.key` (`section[index].key` for a list entry), or ok().
/// A field marked unsetByDefault() passes at the struct's default value.
template <class S> ParamError validateFields(const char* section, const S& s, int index = -1) {
  ParamError e;
  visitFields(s, [&](const auto& f, const auto& value) {
    if (!e.ok() || f.by_hand) return;
    if constexpr (kComparableField<std::decay_t<decltype(value)>>) {
      if (f.unset_default) {
        const S defaults{};
        if (value == defaults.*f.member) return;
      }
    }
    e = detail::validateField(section, f, value, index);
  });
  return e;
}

namespace detail {
/// Checks one number against a rule; "a number > 0" style message.
#define FORMATION_CHECK_NUMBER(section, key, value, rule, expected)                 \
  do {                                                                              \
    const double formation_v_ = static_cast<double>(value);                         \
    if (!(rule)(formation_v_))                                                      \
      return ::formation::detail::paramError(section, key, expected, formation_v_); \
  } while (0)
#define FORMATION_CHECK_VEC(section, key, vec, rule, expected)                   \
  do {                                                                           \
    for (int formation_k_ = 0; formation_k_ < 3; ++formation_k_)                 \
      FORMATION_CHECK_NUMBER(section, key, (vec)[formation_k_], rule, expected); \
  } while (0)
#define FORMATION_CHECK_INT(section, key, value, rule)                                 \
  do {                                                                                 \
    const long long formation_i_ = static_cast<long long>(value);                      \
    if (!(rule)(formation_i_))                                                         \
      return ::formation::detail::paramError(section, key, (rule).expected,            \
                                             static_cast<double>(formation_i_), true); \
  } while (0)
#define FORMATION_CHECK_OK(expr)                         \
  do {                                                   \
    const ::formation::ParamError formation_e_ = (expr); \
    if (!formation_e_.ok()) return formation_e_;         \
  } while (0)
}  // namespace detail

/// `vehicle`: mass, gravity, inertia, arm_length > 0; max_tilt in (0, pi/2) or infinity (none).
template <class Scalar> ParamError validateVehicle(const QuadrotorParams<Scalar>& p) {
  FORMATION_CHECK_OK(validateFields("vehicle", p));
  // The rotors' mixer divides by 2 arm_length^2: it must not underflow to 0 (5e-324 m).
  if (!rules::isPositive(static_cast<double>(2 * p.arm_length * p.arm_length)))
    return detail::paramError(
        "vehicle", "arm_length",
        "a number > 0 whose 2 arm_length^2 (the mixer divides by it) is > 0 and finite",
        static_cast<double>(p.arm_length));
  if (p.hasTiltLimit() || std::isnan(static_cast<double>(p.max_tilt)))
    FORMATION_CHECK_NUMBER("vehicle", "max_tilt", p.max_tilt, rules::tilt,
                           "a number in (0, pi/2) rad (or infinity: none)");
  return {};
}

/// `plant.rotors`: coefficients > 0, max_thrust > 0 with a finite collective (4 max_thrust), a
/// finite yaw ratio torque_coefficient / thrust_coefficient, time_constant >= 0, arm > 0, each
/// rotor's efficiency in [0, 1].
template <class Scalar> ParamError validateRotors(const RotorParams<Scalar>& r) {
  const char* s = "plant.rotors";
  if (r.configuration != RotorConfiguration::x && r.configuration != RotorConfiguration::plus)
    return detail::paramError(s, "configuration", "x or plus", static_cast<double>(r.configuration),
                              true);
  FORMATION_CHECK_OK(
      validateFields(s, r));  // thrust_coefficient, torque_coefficient, time_constant
  FORMATION_CHECK_NUMBER(s, "max_thrust", r.max_thrust, rules::positive,
                         "a number > 0 (N per rotor)");
  FORMATION_CHECK_NUMBER(s, "max_thrust", r.maxCollective(), rules::positive,
                         "a number > 0 whose collective 4 max_thrust is finite");
  FORMATION_CHECK_NUMBER(
      s, "torque_coefficient", r.yawCoefficient(), rules::positive,
      "a number > 0 with torque_coefficient / thrust_coefficient finite and > 0");
  FORMATION_CHECK_NUMBER("vehicle", "arm_length", r.arm_length, rules::positive, "a number > 0");
  if (!rules::isPositive(static_cast<double>(2 * r.arm_length * r.arm_length)))
    return detail::paramError(
        "vehicle", "arm_length",
        "a number > 0 whose 2 arm_length^2 (the mixer divides by it) is > 0 and finite",
        static_cast<double>(r.arm_length));
  for (int i = 0; i < 4; ++i) {
    const double e = static_cast<double>(r.efficiency[i]);
    if (!(e >= 0 && e <= 1))
      return detail::paramError(s, "efficiency",
                                "4 numbers in [0, 1] (the fraction of each rotor's thrust)", e);
  }
  return {};
}

/// `plant` and `attitude_substeps`: substeps 1..10000, thrust limits finite with min < max,
/// rotors, drag >= 0, true mass >= 0 (0: the vehicle's), true inertia all 0 or all > 0.
template <class Scalar> ParamError validatePlant(const PlantOptions<Scalar>& p) {
  FORMATION_CHECK_INT(nullptr, "attitude_substeps", p.attitude_substeps, rules::attitude_substeps);
  if (p.attitude_coupling != AttitudeCoupling::actual &&
      p.attitude_coupling != AttitudeCoupling::commanded)
    return detail::paramError("plant", "attitude_coupling", "actual or commanded",
                              static_cast<double>(p.attitude_coupling), true);
  if (p.integrator != Integrator::rk4 && p.integrator != Integrator::euler)
    return detail::paramError(nullptr, "integrator", "rk4 or euler",
                              static_cast<double>(p.integrator), true);
  if (p.rotational != RotationalModel::euler && p.rotational != RotationalModel::rigid_body)
    return detail::paramError("plant", "rotational", "euler or rigid_body",
                              static_cast<double>(p.rotational), true);
  if (p.limit_thrust) {
    FORMATION_CHECK_NUMBER("plant", "thrust_limits", p.thrust_min, rules::finite,
                           "[min, max] finite, min < max (N)");
    FORMATION_CHECK_NUMBER("plant", "thrust_limits", p.thrust_max, rules::finite,
                           "[min, max] finite, min < max (N)");
    if (!(p.thrust_min < p.thrust_max))
      return detail::paramError("plant", "thrust_limits", "[min, max] with min < max (N)",
                                static_cast<double>(p.thrust_max));
  }
  if (p.has_rotors) FORMATION_CHECK_OK(validateRotors(p.rotors));
  return validateFields("plant", p);  // drag, mass, inertia (each unset at 0)
}

/// `dt` > 0 and the substep dt / attitude_substeps finite and > 0 (not underflowed).
template <class Scalar> ParamError validateStep(Scalar dt, int attitude_substeps) {
  FORMATION_CHECK_NUMBER(nullptr, "dt", dt, rules::positive, "a number > 0");
  FORMATION_CHECK_INT(nullptr, "attitude_substeps", attitude_substeps, rules::attitude_substeps);
  FORMATION_CHECK_NUMBER(
      nullptr, "dt", substepOf(dt, attitude_substeps), rules::positive,
      "a number > 0 whose substep dt / attitude_substeps is > 0 (not below the smallest double)");
  return {};
}

/// `sensors`: noise >= 0; delay >= 0 and a whole multiple (>= 1) of the substep h, at most
/// rules::max_delay_substeps of them.
template <class Scalar>
ParamError validateSensors(const SensorParams<Scalar>& p, NonDeducedT<Scalar> h) {
  const char* s = "sensors";
  FORMATION_CHECK_OK(validateFields(s, p));
  const long n = rules::delaySubsteps(static_cast<double>(p.delay), static_cast<double>(h));
  if (n < 0)
    return detail::paramError(
        s, "delay", "0 or a whole multiple (1, 2, ...) of the substep dt / attitude_substeps",
        static_cast<double>(p.delay));
  if (n > rules::max_delay_substeps)
    return detail::paramError(s, "delay", "at most 100000 substeps dt / attitude_substeps",
                              static_cast<double>(p.delay));
  return {};
}

/// `gains.attitude`: every gain and the filter frequency > 0, bandwidth >= 0 (0: derived), and
/// the command filter for the substep h finite (e^{-wn h} (1 + wn h) and its partners).
template <class Scalar>
ParamError validateAttitudeGains(const AttitudeGains<Scalar>& g, NonDeducedT<Scalar> h) {
  const char* s = "gains.attitude";
  FORMATION_CHECK_OK(validateFields(s, g));
  if (g.design != AttitudeDesign::paper && g.design != AttitudeDesign::robust)
    return detail::paramError(s, "design", "paper or robust", static_cast<double>(g.design), true);
  FORMATION_CHECK_NUMBER(s, "bandwidth", g.bandwidth, rules::nonnegative,
                         "a number > 0 (0: derived)");
  const CommandFilterModel<Scalar> f = CommandFilterModel<Scalar>::make(g.filter_frequency, h);
  const double c[6] = {double(f.phi11), double(f.phi12),  double(f.phi21),
                       double(f.phi22), double(f.gamma1), double(f.gamma2)};
  for (double x : c)
    if (!std::isfinite(x))
      return detail::paramError(
          s, "filter_frequency",
          "a number > 0 whose command filter at the substep dt / attitude_substeps is finite",
          static_cast<double>(g.filter_frequency));
  return {};
}

/// `gains.position` (BSMC, RBF-BSMC and the robust controllers' position loop): every gain > 0.
template <class Scalar> ParamError validatePositionGains(const BsmcPositionGains<Scalar>& g) {
  return validateFields("gains.position", g);
}

namespace detail {
/// An RBF width b: > 0 with 1 / b^2 finite and > 0 (eq. 11); centres linspace(-r, r): r > 0, 2 r finite.
template <class Scalar> ParamError validateRbfShape(const char* s, Scalar b, Scalar center_range) {
  FORMATION_CHECK_NUMBER(s, "b", b, rules::positive, "a number > 0");
  FORMATION_CHECK_NUMBER(s, "b", Scalar(1) / (b * b), rules::positive,
                         "a number > 0 with 1 / b^2 finite and > 0");
  FORMATION_CHECK_NUMBER(s, "center_range", center_range, rules::positive, "a number > 0");
  FORMATION_CHECK_NUMBER(s, "center_range", Scalar(2) * center_range, rules::positive,
                         "a number > 0 with 2 center_range finite");
  return {};
}
/// A per-axis bound: each component finite (< 0: derived; a derived bound is 0 where the
/// vehicle can reject nothing on that axis, e.g. thrust limits below the weight).
template <class Scalar> ParamError validateBound(const char* s, const Vec3<Scalar>& b) {
  for (int k = 0; k < 3; ++k) {
    const double v = static_cast<double>(b[k]);
    if (!std::isfinite(v))
      return paramError(s, "bound", "finite numbers > 0 (< 0: derived; m/s^2)", v);
  }
  return {};
}
}  // namespace detail

/// `gains.rbf`: neurons 1..100000, a > 0, b as validateRbfShape, eta >= 0, beta in [0, 1),
/// initial_weights and update one of their enumerators.
template <class Scalar> ParamError validateRbf(const RbfParams<Scalar>& p) {
  const char* s = "gains.rbf";
  FORMATION_CHECK_OK(validateFields(s, p));
  FORMATION_CHECK_OK(detail::validateRbfShape(s, p.b, p.center_range));
  if (p.initial_weights != RbfInitialWeights::uniform &&
      p.initial_weights != RbfInitialWeights::zero)
    return detail::paramError(s, "initial_weights", "uniform or zero",
                              static_cast<double>(p.initial_weights), true);
  if (p.update != RbfUpdate::per_step && p.update != RbfUpdate::per_stage)
    return detail::paramError(s, "update", "per_step or per_stage", static_cast<double>(p.update),
                              true);
  return {};
}

/// `gains.rbf_robust`: neurons 1..100000, b and center_range as validateRbfShape, bandwidth >= 0
/// (0: derived), leakage >= 0 or < 0 (derived), dead_zone and boundary_layer >= 0, bound, delta > 0.
template <class Scalar> ParamError validateRbfRobust(const RobustRbfParams<Scalar>& p) {
  const char* s = "gains.rbf_robust";
  FORMATION_CHECK_OK(validateFields(s, p));
  FORMATION_CHECK_OK(detail::validateRbfShape(s, p.b, p.center_range));
  FORMATION_CHECK_NUMBER(s, "bandwidth", p.bandwidth, rules::nonnegative,
                         "a number > 0 (0: derived)");
  FORMATION_CHECK_NUMBER(s, "leakage", p.leakage, rules::finite, "a number >= 0 (< 0: derived)");
  FORMATION_CHECK_NUMBER(s, "boundary_layer", p.boundary_layer, rules::nonnegative,
                         "a number > 0 (0: derived)");
  FORMATION_CHECK_OK(detail::validateBound(s, p.bound));
  FORMATION_CHECK_NUMBER(s, "delta", p.delta, rules::positive, "a number > 0");
  if (p.initial_weights != RbfInitialWeights::uniform &&
      p.initial_weights != RbfInitialWeights::zero)
    return detail::paramError(s, "initial_weights", "uniform or zero",
                              static_cast<double>(p.initial_weights), true);
  if (p.learning != RbfLearning::prediction && p.learning != RbfLearning::tracking &&
      p.learning != RbfLearning::composite)
    return detail::paramError(s, "learning", "prediction, tracking or composite",
                              static_cast<double>(p.learning), true);
  return {};
}

/// `gains.dob`: bandwidth and boundary_layer >= 0 (0: derived), bound.
template <class Scalar> ParamError validateObserver(const ObserverParams<Scalar>& p) {
  const char* s = "gains.dob";
  FORMATION_CHECK_NUMBER(s, "bandwidth", p.bandwidth, rules::nonnegative,
                         "a number > 0 (0: derived)");
  FORMATION_CHECK_NUMBER(s, "boundary_layer", p.boundary_layer, rules::nonnegative,
                         "a number > 0 (0: derived)");
  FORMATION_CHECK_OK(detail::validateBound(s, p.bound));
  return {};
}

/// `gains.smc` (SmcPositionController<Scalar>::Params): lambda, epsilon > 0; k_p, k_s >= 0.
template <class SmcParams> ParamError validateSmc(const SmcParams& p) {
  return validateFields("gains.smc", p);
}

/// `gains.mpc` (any Params with the fields of MpcPositionController<Scalar>::Params; generic so
/// that this header does not need the QP solver's): horizon 1..1000, max_iterations 1..1000000,
/// prediction_dt, r_input, tolerance > 0; q_position, q_velocity, terminal_weight >= 0;
/// u_min < u_max on every axis (not NaN).
template <class MpcParams> ParamError validateMpc(const MpcParams& p) {
  const char* s = "gains.mpc";
  FORMATION_CHECK_OK(validateFields(s, p));
  for (int k = 0; k < 3; ++k) {
    const double lo = static_cast<double>(p.u_min[k]), hi = static_cast<double>(p.u_max[k]);
    if (!(lo < hi) || lo == std::numeric_limits<double>::infinity() ||
        hi == -std::numeric_limits<double>::infinity())
      return detail::paramError(s, "u_max", "u_min below u_max on every axis", hi);
  }
  return {};
}

/// `plant.ground_crash_speed` > 0 when the ground is on.
template <class Scalar> ParamError validateGround(const GroundParams<Scalar>& g) {
  if (g.enabled)
    return validateFields("plant", g);  // ground_crash_speed: only with the ground on (by hand)
  return {};
}

/// One Dryden component (`wind[index]`): sigma >= 0, length_scale and airspeed > 0, and its
/// filters for the substep h finite (beta = airspeed / length_scale sets them: e^{-beta h},
/// beta^2, 1 / beta^3; a value far out of scale gives inf or NaN).
template <class Scalar>
ParamError validateDryden(const DrydenParams<Scalar>& d, NonDeducedT<Scalar> h, int index) {
  const char* s = "wind";
  FORMATION_CHECK_OK(validateFields(s, d, index));
  const DrydenModel<Scalar> m = DrydenModel<Scalar>::make(d, h);
  bool finite = std::isfinite(static_cast<double>(m.a_u)) &&
                std::isfinite(static_cast<double>(m.b_u)) &&
                std::isfinite(static_cast<double>(m.sigma_u));
  for (int j = 0; j < 2; ++j)
    finite = finite && m.phi[j].allFinite() && m.chol_q[j].allFinite() && m.chol_p[j].allFinite() &&
             m.c[j].allFinite();
  if (!finite) {
    // Blame the value farther out of scale: the airspeed, or the length scale furthest from 1 m.
    double worst = 0, length = 1;
    for (int k = 0; k < 3; ++k) {
      const double l = std::abs(std::log10(static_cast<double>(d.length_scale[k])));
      if (l > worst) {
        worst = l;
        length = static_cast<double>(d.length_scale[k]);
      }
    }
    const char* expected =
        "airspeed and length_scale whose ratio beta = airspeed / length_scale gives finite "
        "turbulence filters at the "
        "substep dt / attitude_substeps";
    if (std::abs(std::log10(static_cast<double>(d.airspeed))) >= worst)
      return detail::paramError(s, "airspeed", expected, static_cast<double>(d.airspeed), false,
                                index);
    return detail::paramError(s, "length_scale", expected, length, false, index);
  }
  return {};
}

/// `wind[i]`: every component's numbers finite, a duration > 0 where it has one, the Dryden ones
/// as validateDryden for the substep h.
template <class Scalar> ParamError validateWind(const Wind<Scalar>& w, NonDeducedT<Scalar> h) {
  for (std::size_t i = 0; i < w.components.size(); ++i) {
    const WindComponent<Scalar>& c = w.components[i];
    const int index = static_cast<int>(i);
    if (c.type == WindType::dryden) {
      FORMATION_CHECK_OK(validateDryden(c.dryden, h, index));
      continue;
    }
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(static_cast<double>(c.amplitude[k])))
        return detail::paramError("wind", "amplitude", "3 finite numbers",
                                  static_cast<double>(c.amplitude[k]), false, index);
    if (!std::isfinite(static_cast<double>(c.start)))
      return detail::paramError("wind", "start", "a finite number", static_cast<double>(c.start),
                                false, index);
    if ((c.type == WindType::rectangle || c.type == WindType::one_minus_cosine) &&
        !rules::isPositive(static_cast<double>(c.duration)))
      return detail::paramError("wind", "duration", "a number > 0", static_cast<double>(c.duration),
                                false, index);
    if (!std::isfinite(static_cast<double>(c.angular_frequency)))
      return detail::paramError("wind", "angular_frequency", "a finite number",
                                static_cast<double>(c.angular_frequency), false, index);
    if (!std::isfinite(static_cast<double>(c.phase)))
      return detail::paramError("wind", "phase", "a finite number", static_cast<double>(c.phase),
                                false, index);
    if (c.type == WindType::series && c.series) {
      // The samples as the plant sees them, scale x value (x mass for kind acceleration), finite:
      // the loader's rule, here so that a scale changed after loading (a batch's wind_scale, a
      // C++ or Python user's struct) is held to it too. A gain <= 1 keeps finite samples finite.
      const double gain =
          std::abs(static_cast<double>(c.scale)) *
          (c.kind == WindKind::acceleration ? std::abs(static_cast<double>(c.mass)) : 1.0);
      const char* expected =
          "a scale whose scaled samples (scale x the largest sample, x mass for kind acceleration) "
          "are finite";
      if (!std::isfinite(gain))
        return detail::paramError("wind", "scale", expected, static_cast<double>(c.scale), false,
                                  index);
      if (gain > 1) {
        const double limit = std::numeric_limits<double>::max() / gain;
        for (const auto& v : c.series->value)
          for (int k = 0; k < 3; ++k)
            if (!(std::abs(static_cast<double>(v[k])) <= limit))
              return detail::paramError("wind", "scale", expected, static_cast<double>(c.scale),
                                        false, index);
      }
    }
  }
  return {};
}

/// The drag force of the air-velocity components (`kind: velocity`), plant.drag x the largest air
/// speed they can sum to (each component's largest |amplitude| or scale x its largest sample),
/// finite with a factor 2 of room for the vehicle's own speed: a finite 1e308 m/s series through a
/// drag of 2 N s/m is an infinite force at t = 0. Reported at the component that adds the most.
template <class Scalar>
ParamError validateAirDrag(const Wind<Scalar>& w, const PlantOptions<Scalar>& p) {
  if (!p.drag.any()) return {};
  double air = 0, most = -1;
  int worst = -1;
  bool worst_series = false;
  for (std::size_t i = 0; i < w.components.size(); ++i) {
    const WindComponent<Scalar>& c = w.components[i];
    if (c.kind != WindKind::velocity || c.type == WindType::dryden) continue;
    double speed = 0;
    if (c.type == WindType::series) {
      if (!c.series) continue;
      for (const auto& v : c.series->value)
        for (int k = 0; k < 3; ++k) speed = std::max(speed, std::abs(static_cast<double>(v[k])));
      speed *= std::abs(static_cast<double>(c.scale));
    } else {
      for (int k = 0; k < 3; ++k)
        speed = std::max(speed, std::abs(static_cast<double>(c.amplitude[k])));
    }
    air += speed;
    if (speed > most || std::isnan(speed)) {
      most = speed;
      worst = static_cast<int>(i);
      worst_series = c.type == WindType::series;
    }
  }
  if (worst < 0) return {};
  double drag = 0;
  for (int k = 0; k < 3; ++k) drag = std::max(drag, std::abs(static_cast<double>(p.drag[k])));
  if (std::isfinite(2 * drag * air)) return {};
  const WindComponent<Scalar>& c = w.components[static_cast<std::size_t>(worst)];
  if (worst_series)
    return detail::paramError("wind", "scale",
                              "a scale whose air velocity (scale x the largest sample) times "
                              "plant.drag is a finite force",
                              static_cast<double>(c.scale), false, worst);
  double a = 0;
  for (int k = 0; k < 3; ++k) a = std::max(a, std::abs(static_cast<double>(c.amplitude[k])));
  return detail::paramError(
      "wind", "amplitude",
      "an air velocity whose force through plant.drag (drag x speed) is finite", a, false, worst);
}

/// The drag's decay rate drag / true mass at the substep h must stay inside the integrator's
/// stability region (rules::stabilityLimit): beyond it the explicit integrator amplifies what
/// the drag damps (a true mass of 1e-300 kg with drag 0.1 N s/m: non-finite in the first step).
/// Reported at plant.mass when it is set, else at plant.drag.
template <class Scalar> ParamError validateDragStability(const QuadrotorParams<Scalar>& vehicle,
                                                         const PlantOptions<Scalar>& p,
                                                         NonDeducedT<Scalar> h) {
  if (!p.drag.any()) return {};
  const double mass = static_cast<double>(p.mass > 0 ? p.mass : vehicle.mass);
  const double limit = rules::stabilityLimit(p.integrator);
  for (int k = 0; k < 3; ++k) {
    const double rate = static_cast<double>(p.drag[k]) / mass;
    if (!(rate * static_cast<double>(h) <= limit)) {
      if (p.mass > 0)
        return detail::paramError(
            "plant", "mass",
            p.integrator == Integrator::euler
                ? "a mass with drag / mass * substep <= 2 (the euler integrator's stability limit)"
                : "a mass with drag / mass * substep <= 2.785 (the rk4 integrator's stability "
                  "limit)",
            static_cast<double>(p.mass));
      return detail::paramError(
          "plant", "drag",
          p.integrator == Integrator::euler
              ? "drag with drag / mass * substep <= 2 (the euler integrator's stability limit)"
              : "drag with drag / mass * substep <= 2.785 (the rk4 integrator's stability limit)",
          static_cast<double>(p.drag[k]));
    }
  }
  return {};
}

/// The position controller's parameters, by type.
template <class Scalar> ParamError validatePositionParams(const BsmcPositionGains<Scalar>& p) {
  return validatePositionGains(p);
}
template <class Scalar> ParamError validatePositionParams(const RbfBsmcParams<Scalar>& p) {
  FORMATION_CHECK_OK(validatePositionGains(p.position));
  return validateRbf(p.rbf);
}
template <class Scalar>
ParamError validatePositionParams(const BsmcEstimatorParams<Scalar, RobustRbfParams<Scalar>>& p) {
  FORMATION_CHECK_OK(validatePositionGains(p.position));
  return validateRbfRobust(p.estimator);
}
template <class Scalar>
ParamError validatePositionParams(const BsmcEstimatorParams<Scalar, ObserverParams<Scalar>>& p) {
  FORMATION_CHECK_OK(validatePositionGains(p.position));
  return validateObserver(p.estimator);
}
template <class P> auto validatePositionParams(const P& p) -> decltype(p.k_s, ParamError()) {
  return validateSmc(p);
}
template <class P> auto validatePositionParams(const P& p)
    -> decltype(p.max_iterations, ParamError()) {
  return validateMpc(p);
}
/// A controller outside the library (a user's, a test build's: registry.hpp): the check
/// `ParamError validateControllerParams(const Params&)` declared beside its Params (found by
/// argument-dependent lookup).
template <class P> auto validatePositionParams(const P& p)
    -> decltype(validateControllerParams(p)) {
  return validateControllerParams(p);
}

/// Every parameter of a closed-loop model and what is derived from it (file comment), in the
/// order of the scenario file: dt and the substep, vehicle, plant, ground, the air wind, the
/// sensors, the attitude gains and their filter, the drag's stability, the position
/// controller. The values left to be derived ("0: derived", "< 0: derived") pass: this is
/// the scenario loader's check of what a file may hold. validateModel checks the model is
/// also derived.
template <class Controller> ParamError validateParameters(const UavModel<Controller>& m) {
  using Scalar = typename Controller::Scalar;
  FORMATION_CHECK_OK(validateStep(m.dt, m.plant.attitude_substeps));
  const Scalar h = substepOf(m.dt, m.plant.attitude_substeps);
  FORMATION_CHECK_OK(validateVehicle(m.vehicle));
  FORMATION_CHECK_OK(validatePlant(m.plant));
  FORMATION_CHECK_OK(validateGround(m.ground));
  FORMATION_CHECK_OK(validateWind(m.air, h));
  FORMATION_CHECK_OK(validateAirDrag(m.air, m.plant));
  FORMATION_CHECK_OK(validateSensors(m.sensors, h));
  FORMATION_CHECK_OK(validateAttitudeGains(m.attitude, h));
  FORMATION_CHECK_OK(validateDragStability(m.vehicle, m.plant, h));
  return validatePositionParams(m.position);
}

namespace detail {
/// What a value left to be derived is refused with: the call that fills it.
inline constexpr const char* kUnderived =
    "the value deriveDefaults(model) fills in (call it after filling the model, before making its "
    "data)";

template <class Scalar> ParamError underivedBound(const char* s, const Vec3<Scalar>& b) {
  for (int k = 0; k < 3; ++k)
    if (b[k] < 0) return paramError(s, "bound", kUnderived, static_cast<double>(b[k]));
  return {};
}
template <class Scalar, class E>
ParamError underivedEpsilon(const BsmcEstimatorParams<Scalar, E>& p) {
  if (p.position.epsilon != p.estimator.boundary_layer)
    return paramError(
        "gains.position", "epsilon",
        "the estimator's boundary_layer, which deriveDefaults(model) copies to it (call it after "
        "filling the model, before making its data)",
        static_cast<double>(p.position.epsilon));
  return {};
}
template <class Scalar>
ParamError underivedPosition(const BsmcEstimatorParams<Scalar, RobustRbfParams<Scalar>>& p) {
  const char* s = "gains.rbf_robust";
  const RobustRbfParams<Scalar>& e = p.estimator;
  if (!(e.bandwidth > 0))
    return paramError(s, "bandwidth", kUnderived, static_cast<double>(e.bandwidth));
  if (e.leakage < 0) return paramError(s, "leakage", kUnderived, static_cast<double>(e.leakage));
  if (!(e.boundary_layer > 0))
    return paramError(s, "boundary_layer", kUnderived, static_cast<double>(e.boundary_layer));
  FORMATION_CHECK_OK(underivedBound(s, e.bound));
  return underivedEpsilon(p);
}
template <class Scalar>
ParamError underivedPosition(const BsmcEstimatorParams<Scalar, ObserverParams<Scalar>>& p) {
  const char* s = "gains.dob";
  const ObserverParams<Scalar>& e = p.estimator;
  if (!(e.bandwidth > 0))
    return paramError(s, "bandwidth", kUnderived, static_cast<double>(e.bandwidth));
  if (!(e.boundary_layer > 0))
    return paramError(s, "boundary_layer", kUnderived, static_cast<double>(e.boundary_layer));
  FORMATION_CHECK_OK(underivedBound(s, e.bound));
  return underivedEpsilon(p);
}
template <class P> ParamError underivedPosition(const P&) { return {}; }  // derives nothing

/// The values deriveDefaults fills, of a UavModel or a ControllerModel.
template <class M> ParamError validateDerivedOf(const M& m) {
  if (m.attitude.design == AttitudeDesign::robust && !(m.attitude.bandwidth > 0))
    return paramError("gains.attitude", "bandwidth", kUnderived,
                      static_cast<double>(m.attitude.bandwidth));
  return underivedPosition(m.position);
}
}  // namespace detail

/// Whether every value left to be derived has been (deriveDefaults): the robust attitude
/// design's bandwidth, the robust RBF's and the observer's bandwidth, leakage, boundary layer
/// and bound, and the position loop's epsilon equal to the estimator's boundary layer. A
/// model flown without them flies the wrong law silently (a robust estimator with its
/// bandwidth left at 0 never learns); the error names deriveDefaults.
template <class Controller> ParamError validateDerived(const UavModel<Controller>& m) {
  return detail::validateDerivedOf(m);
}
template <class Controller> ParamError validateDerived(const ControllerModel<Controller>& m) {
  return detail::validateDerivedOf(m);
}

/// validateParameters, then validateDerived: the model is valid and ready to fly. Call it
/// after filling the model and deriveDefaults(model), before makeUavData and step.
template <class Controller> ParamError validateModel(const UavModel<Controller>& m) {
  FORMATION_CHECK_OK(validateParameters(m));
  return validateDerived(m);
}

/// plant.downwash (downwash.hpp): every parameter within the range the scenario loader applies.
template <class Scalar> ParamError validateDownwash(const DownwashParams<Scalar>& p) {
  const char* s = "plant.downwash";
  FORMATION_CHECK_OK(validateFields(s, p));
  // What the model derives from them must not underflow to 0 (nor overflow): the disk area
  // 4 pi R^2, 2 rho A (the induced velocity divides by it) and the jet scale B S sqrt(2 A / pi).
  // Each is reported at the parameter that took it out of range, with its value.
  const double R = static_cast<double>(p.rotor_radius), rho = static_cast<double>(p.air_density);
  const double area = static_cast<double>(p.diskArea());
  if (!rules::isPositive(area))
    return detail::paramError(
        s, "rotor_radius", "a number in (0, 10] m whose disk area 4 pi rotor_radius^2 is > 0", R);
  if (!rules::isPositive(static_cast<double>(Scalar(2) * p.air_density * p.diskArea()))) {
    if (std::abs(std::log(rho)) >= std::abs(std::log(area)))
      return detail::paramError(s, "air_density",
                                "a number in (0, 100] kg/m^3 whose 2 air_density x disk area (the "
                                "induced velocity divides by it) is > 0",
                                rho);
    return detail::paramError(s, "rotor_radius",
                              "a number in (0, 10] m whose 2 air_density x disk area (the induced "
                              "velocity divides by it) is > 0",
                              R);
  }
  if (!rules::isPositive(static_cast<double>(p.jetScale()))) {
    const double B = static_cast<double>(p.decay), S = static_cast<double>(p.spread);
    if (B <= S)
      return detail::paramError(
          s, "decay",
          "a number in (0, 100] whose jet scale decay x spread x sqrt(2 disk area / pi) is > 0", B);
    return detail::paramError(
        s, "spread",
        "a number in (0, 10] whose jet scale decay x spread x sqrt(2 disk area / pi) is > 0", S);
  }
  return {};
}

/// The key of an error as in the scenario file, e.g. "plant.rotors.max_thrust", "wind[2].airspeed".
inline int formatParamKey(const ParamError& e, char* out, std::size_t size) {
  if (e.ok()) return std::snprintf(out, size, "%s", "");
  if (!e.section) return std::snprintf(out, size, "%s", e.key);
  if (e.index >= 0) return std::snprintf(out, size, "%s[%d].%s", e.section, e.index, e.key);
  return std::snprintf(out, size, "%s.%s", e.section, e.key);
}

/// The message `KEY: expected WHAT, got VALUE` (snprintf's return value; "" when ok()).
inline int formatParamError(const ParamError& e, char* out, std::size_t size) {
  if (e.ok()) return std::snprintf(out, size, "%s", "");
  char key[96];
  formatParamKey(e, key, sizeof key);
  if (e.integer)
    return std::snprintf(out, size, "%s: expected %s, got %.0f", key, e.expected, e.value);
  return std::snprintf(out, size, "%s: expected %s, got %.17g", key, e.expected, e.value);
}

#undef FORMATION_CHECK_NUMBER
#undef FORMATION_CHECK_VEC
#undef FORMATION_CHECK_INT
#undef FORMATION_CHECK_OK

}  // namespace formation
