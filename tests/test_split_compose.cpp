// The closed loop's step against its two halves called by hand (tests/support/canonical_loop.hpp)
// and against the step as it was before the split (tests/support/step_before_split.hpp), bit for
// bit: on every feature of the plant and on every file of config/. Apart from test_split.cpp
// because it is the heaviest file to compile (every controller three ways): the sanitizer build
// leaves it out (.ci/run), as it leaves out its runs on every config file.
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

// ---- the composition ---------------------------------------------------------------------------

namespace {
// step(), the canonical loop and the step as it was before the split, side by side from the
// same start, compared after every step.
template <class C, class Ref, class WindFn>
long compareWithStep(const UavModel<C>& model, const QuadrotorState<double>& x0, std::uint64_t seed, long steps,
                     const Ref& reference, const WindFn& wind, double divergence_limit = 1e3) {
  auto data = makeUavData(model, x0, seed);
  auto before = makeUavData(model, x0, seed);
  const ControllerModel<C> cm = controllerModel(model);
  const VehicleModel<double> vm = vehicleModel(model);
  auto cd = makeControllerData(cm, seed, x0);
  auto vd = makeVehicleData(vm, x0, seed);
  long k = 0;
  for (; k < steps; ++k) {
    const double t = static_cast<double>(k) * model.dt;
    const FollowerReference<double> ref = reference(t);
    if (!data.state.allFinite() || !((data.state.position - ref.translation.position).norm() <= divergence_limit))
      break;
    const StepReport a = step(model, data, ref, wind, t);
    const testing::CanonicalReport b = testing::canonicalStep(cm, vm, cd, vd, ref, wind, t);
    INFO(C::name << " step " << k);
    if (!model.has_safety) {  // the step before the split has no safety filter
      const StepReport c = testing::stepBeforeSplit(model, before, ref, wind, t);
      REQUIRE(sameBits(data.state, before.state));
      REQUIRE(sameBits(data.input.thrust, before.input.thrust));
      REQUIRE(sameBits(data.input.torque, before.input.torque));
      REQUIRE(sameBits(data.position_output.D_hat, before.position_output.D_hat));
      REQUIRE(a.finite == c.finite);
      REQUIRE(a.thrust_limited == c.thrust_limited);
      REQUIRE(a.tilt_limited == c.tilt_limited);
      REQUIRE(a.rotor_saturated == c.rotor_saturated);
      REQUIRE(a.ground_crash == c.ground_crash);
      if (model.physical()) REQUIRE(sameBits(data.plant.disturbance, before.plant.disturbance));
    }
    REQUIRE(sameBits(data.state, vd.state));
    REQUIRE(sameBits(data.input.thrust, vd.input.thrust));
    REQUIRE(sameBits(data.input.torque, vd.input.torque));
    REQUIRE(sameBits(data.position_output.U, cd.position_output.U));
    REQUIRE(sameBits(data.position_output.D_hat, cd.position_output.D_hat));
    if (model.physical()) REQUIRE(sameBits(data.plant.disturbance, b.disturbance_at_start));
    REQUIRE(a.finite == b.finite);
    REQUIRE(a.ground_crash == b.ground_crash);
    REQUIRE(a.rotor_saturated == b.rotor_saturated);
    REQUIRE(a.thrust_limited == b.thrust_limited);
    REQUIRE(a.tilt_limited == b.tilt_limited);
    if (!a.finite || a.ground_crash) break;
  }
  return k;
}
}  // namespace

TEST_CASE("the canonical loop equals step on every feature of the plant", "[split][compose]") {
  const LeaderTrajectory<double> leader = HarmonicTrajectory<double>::inspectionPath();
  WindComponent<double> sine;
  sine.type = WindType::sine;
  sine.amplitude = V3(1, -1, 0.5);
  sine.angular_frequency = 1;
  const Wind<double> wind{{sine}};
  auto reference = [&](double t) { return followerReference(evaluate(leader, t), V3(2, 0, 0)); };
  QuadrotorState<double> x0;
  x0.position = V3(1, 2, 3);
  forEachController<double>([&](auto tag) {
    using C = typename decltype(tag)::type;
    for (auto coupling : {AttitudeCoupling::commanded, AttitudeCoupling::actual})
      for (bool physical : {false, true})
        for (bool robust : {false, true}) {
          UavModel<C> model;
          model.plant.attitude_coupling = coupling;
          model.plant.attitude_substeps = 3;
          if (physical) testing::setAllFeatures(model);
          if (robust) {
            model.attitude.design = AttitudeDesign::robust;
            model.plant.limit_thrust = true;
            model.plant.thrust_max = 3 * model.vehicle.mass * model.vehicle.gravity;
          }
          deriveDefaults(model);
          CHECK(compareWithStep(model, x0, 11, 300, reference, wind) > 50);
        }
  });
}

#ifdef FORMATION_HAVE_SIM_CORE
#include <filesystem>

#include "sim_test_files.hpp"
#include "simulation.hpp"

// Every shipped scenario, every controller of the registry (not only the file's), every UAV,
// the whole duration: the loop written by hand gives step's bits at every step.
TEST_CASE("the canonical loop equals step on every file of config", "[split][compose][config]") {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(std::string(FORMATION_SOURCE_DIR) + "/config")) {
    const std::string rel = fs::relative(e.path(), FORMATION_SOURCE_DIR).string();
    if (e.path().extension() == ".yaml" && rel.find("config/batch/") != 0 && rel.find("config/tune/") != 0)
      files.push_back(rel);
  }
  std::sort(files.begin(), files.end());
  REQUIRE(files.size() >= 15);
  for (const std::string& file : files) {
    const sim::Scenario s = testing::loadSourceScenario(file);
    const LeaderTrajectory<double> leader = s.leader.build();
    const FormationSchedule<double> schedule = s.formationSchedule();
    forEachController<double>([&](auto tag) {
      using C = typename decltype(tag)::type;
      for (std::size_t i = 0; i < s.uavCount(); ++i) {
        UavModel<C> model = sim::uavModelFor<C>(s);
        const Wind<double> wind = Wind<double>{s.wind}.forUav(i);  // as the runner flies UAV i
        model.air = wind.airPart();
        QuadrotorState<double> x0;
        x0.position = s.initial_positions[i];
        x0.euler.z() = s.initial_yaws[i];
        auto reference = [&](double t) { return followerReference(evaluate(leader, t), schedule.offset(i, t)); };
        INFO(file << " " << C::name << " UAV " << i + 1);
        const long flown = compareWithStep(model, x0, deriveSeed(s.seed, i), s.steps(), reference, wind,
                                           s.divergence_limit);
        CHECK(flown > 0);
      }
    });
  }
}
#endif

