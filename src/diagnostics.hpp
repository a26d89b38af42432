#pragma once
// What the loaders report: an input error with its place in the file, a usage error, and a warning. The
// bottom of src/ with text.hpp: the YAML reader, the scenario and batch loaders and the
// runner's budget checks throw and collect these.

#include <stdexcept>
#include <string>
#include <utility>

namespace formation::sim {

/// An input error with its place: printed as `FILE:LINE:COLUMN: error: WHAT`.
struct InputError : std::runtime_error {
  /// The message is kept escaped (printable(), text.hpp): what() is a C string, and a NUL byte
  /// quoted from a user's value would otherwise end it there (the rest of the message lost).
  InputError(std::string file_, int line_, int column_, const std::string& what_);
  std::string file;
  int line, column;  // 1-based
  /// False when the offending node has no place in the text (none at all, or a node built in
  /// memory: one the Python module set from Python); line and column are then 1:1. Only the
  /// Python module looks at it (markPlaced in yaml_reader.hpp).
  bool placed = true;
  std::string format() const;
};

/// A command-line usage error (an option's value, a `--controllers` list, a `--set`): printed
/// as `formation_sim: error: MESSAGE`, exit 2; no place in a file.
struct UsageError {
  std::string message;
};

/// A warning: a valid but physically questionable scenario.
struct Warning {
  std::string file;
  int line = 1, column = 1;
  std::string message;
  bool placed = true;  ///< as InputError::placed
  std::string format() const;
};

}  // namespace formation::sim
