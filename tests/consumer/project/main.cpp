// Ten lines of the paper's loop from a downstream project: one UAV, RBF-BSMC, a step of wind.
#include <formation/formation.hpp>

#include <cstdio>

int main() {
  using namespace formation;
  UavModel<RbfBsmcController<double>> model;  // Table 1 vehicle, Table 2 gains, code RBF values
  model.plant.attitude_coupling = AttitudeCoupling::commanded;
  deriveDefaults(model);  // a no-op for RBF-BSMC; the robust controllers derive their estimator's values
  if (const ParamError e = validateModel(model)) {
    char text[256];
    formatParamError(e, text, sizeof text);
    std::printf("error: %s\n", text);
    return 2;
  }
  QuadrotorState<double> start;
  start.position = {1, 0, 4};
  auto data = makeUavData(model, start, /*seed=*/1);
  HoverTrajectory<double> leader;
  leader.position = {0, 0, 5};
  WindComponent<double> gust;
  gust.type = WindType::step;
  gust.amplitude = {2, 1, 0.5};
  gust.start = 2.0;
  const Wind<double> wind{{gust}};
  for (int k = 0; k < 1000; ++k) {
    const double t = k * model.dt;
    step(model, data, followerReference(leader(t), Vec3<double>::Zero()), wind, t);
  }
  const double error = (data.state.position - leader.position).norm();
  std::printf("error after 10 s: %.3g m\n", error);
  return error < 0.01 ? 0 : 1;
}
