#pragma once
// A ParamError's text as a C++ user reads it (formation/validate.hpp's formatters).
#include <string>

#include <formation/validate.hpp>

namespace formation::testing {

/// The message of `e` (formatParamError).
inline std::string message(const ParamError& e) {
  char text[256];
  formatParamError(e, text, sizeof text);
  return text;
}

/// The key of `e` (formatParamKey).
inline std::string key(const ParamError& e) {
  char text[128];
  formatParamKey(e, text, sizeof text);
  return text;
}

}  // namespace formation::testing
