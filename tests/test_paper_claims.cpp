// The paper's comparison on the shipped scenario files, and the MPC's bounds in every trace.
#ifdef FORMATION_HAVE_SIM_CORE
#include <catch2/catch.hpp>

#include <map>

#include "scenario.hpp"
#include "simulation.hpp"
#include "sim_test_files.hpp"

using namespace formation;
using namespace formation::sim;

namespace {
Scenario load(const std::string& relative) { return formation::testing::loadSourceScenario(relative); }
}  // namespace

TEST_CASE("published setup: RBF-BSMC's settled RMS error is below every baseline's", "[paper]") {
  for (const char* file : {"config/scenario1.yaml", "config/scenario2.yaml"}) {
    const Scenario s = load(file);
    REQUIRE(s.controllers == knownControllers());
    RunOptions opt;
    opt.keep_traces = false;
    const auto runs = runScenario(s, opt);
    std::map<std::pair<std::string, int>, Metrics> m;
    for (const auto& r : runs) m[{r.controller, r.uav}] = r.metrics;
    for (int uav = 1; uav <= static_cast<int>(s.uavCount()); ++uav) {
      const Metrics& rbf = m.at({"rbf_bsmc", uav});
      REQUIRE(!(rbf.diverged_at == rbf.diverged_at));
      for (const char* baseline : {"bsmc", "smc", "mpc"}) {
        const Metrics& b = m.at({baseline, uav});
        INFO(file << " UAV " << uav << ": rbf_bsmc " << rbf.rmse_settled << " m, " << baseline << " "
                  << b.rmse_settled << " m");
        CHECK(!(b.diverged_at == b.diverged_at));  // finite: did not diverge
        CHECK(b.max_settled < 5.0);                // and bounded
        CHECK(rbf.rmse_settled < b.rmse_settled);
      }
    }
  }
}

TEST_CASE("the MPC's commanded U stays within its box at every step of every shipped scenario", "[paper][mpc]") {
  using Mpc = MpcPositionController<double>;
  struct Case {
    const char* file;
    bool default_box;  // replace the file's MPC box with the library default (a real quadrotor's)
  };
  long total_at_bound = 0;
  for (const Case c : {Case{"config/scenario1.yaml", false}, Case{"config/scenario1.yaml", true},
                       Case{"config/scenario2.yaml", false}, Case{"config/gusts.yaml", false},
                       Case{"config/physical/scenario1.yaml", false}, Case{"config/as_printed/scenario2.yaml", true}}) {
    const char* file = c.file;
    Scenario s = load(file);
    if (c.default_box) s.mpc = Mpc::Params{};
    UavModel<Mpc> model;
    model.vehicle = s.vehicle;
    model.plant = s.plant;
    model.attitude = s.attitude_gains;
    model.position = s.mpc;
    model.dt = s.dt;
    const LeaderTrajectory<double> leader = s.leader.build();
    const Wind<double> wind{s.wind};
    long steps_checked = 0, steps_at_bound = 0;
    double worst_violation = 0;
    for (std::size_t i = 0; i < s.uavCount(); ++i) {
      QuadrotorState<double> x0;
      x0.position = s.initial_positions[i];
      x0.euler.z() = s.initial_yaws[i];
      auto data = makeUavData(model, x0, 1);
      for (long k = 0; k < s.steps(); ++k) {
        const double t = static_cast<double>(k) * s.dt;
        const auto ref = followerReference(evaluate(leader, t), s.offsets[i]);
        if (!data.state.allFinite() || (data.state.position - ref.translation.position).norm() > s.divergence_limit)
          break;
        step(model, data, ref, wind, t);
        const Vec3<double>& U = data.position_output.U;
        for (int a = 0; a < 3; ++a) {
          worst_violation = std::max({worst_violation, s.mpc.u_min[a] - U[a], U[a] - s.mpc.u_max[a]});
          if (U[a] == s.mpc.u_min[a] || U[a] == s.mpc.u_max[a]) ++steps_at_bound;
        }
        ++steps_checked;
      }
    }
    INFO(file << (c.default_box ? " (default box)" : "") << ": " << steps_checked << " steps, " << steps_at_bound
              << " components at a bound, worst violation " << worst_violation);
    CHECK(steps_checked > 1000);
    CHECK(worst_violation <= 0.0);
    if (c.default_box) CHECK(steps_at_bound > 100);  // the paper's wind saturates a real quadrotor's box
    total_at_bound += steps_at_bound;
  }
  CHECK(total_at_bound > 0);
}
#endif
