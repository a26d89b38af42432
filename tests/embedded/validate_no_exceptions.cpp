// formation/validate.hpp as a microcontroller build uses it: compiled with -fno-exceptions
// -fno-rtti (tests/CMakeLists.txt), every check an error value. Exit 0 when each bad field is
// reported with its scenario key and the message format, 1 otherwise (the line says which).
#include <cstdio>
#include <cstring>

#include <formation/validate.hpp>

namespace {
int failures = 0;
void expect(const formation::ParamError& e, const char* message) {
  char text[256];
  formatParamError(e, text, sizeof text);
  if (std::strcmp(text, message) != 0) {
    std::printf("FAIL: got '%s', expected '%s'\n", text, message);
    ++failures;
  }
}
}  // namespace

int main() {
  using namespace formation;
  UavModel<Bsmcd> m;
  expect(validateModel(m), "");
  m.plant.attitude_substeps = 1000000000;
  expect(validateModel(m), "attitude_substeps: expected an integer from 1 to 10000, got 1000000000");
  m.plant.attitude_substeps = 1;
  m.plant.has_rotors = true;
  m.plant.rotors.max_thrust = 0;
  expect(validateModel(m), "plant.rotors.max_thrust: expected a number > 0 (N per rotor), got 0");
  UavModel<RbfBsmcRobustf> f;  // the float instantiation, as on a microcontroller
  expect(validateModel(f), "gains.rbf_robust.bandwidth: expected the value deriveDefaults(model) fills in (call it after filling the model, before making its data), got 0");
  deriveDefaults(f);
  expect(validateModel(f), "");
  f.position.estimator.neurons = -1;
  expect(validateModel(f), "gains.rbf_robust.neurons: expected an integer from 1 to 100000, got -1");
  f.position.estimator.neurons = 50;
  f.sensors.delay = 1e-12f;
  expect(validateModel(f), "sensors.delay: expected 0 or a whole multiple (1, 2, ...) of the substep dt / attitude_substeps, got 9.999999960041972e-13");
  return failures ? 1 : 0;
}
