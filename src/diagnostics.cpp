#include "diagnostics.hpp"

#include "text.hpp"

namespace formation::sim {

InputError::InputError(std::string file_, int line_, int column_, const std::string& what_)
    : std::runtime_error(printable(what_)), file(std::move(file_)), line(line_), column(column_) {}

std::string InputError::format() const {
  // Escaped: a value quoted in the message may hold ESC or BEL bytes (terminal control) or a
  // line break; a long path is shortened in the middle.
  return printable(shortened(file, 200) + ":" + std::to_string(line) + ":" +
                   std::to_string(column) + ": error: " + what());
}

std::string Warning::format() const {
  return printable(shortened(file, 200) + ":" + std::to_string(line) + ":" +
                   std::to_string(column) + ": warning: " + message);
}

}  // namespace formation::sim
