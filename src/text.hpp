#pragma once
// Small text helpers shared by the scenario and batch loaders' error messages.
#include <cstddef>
#include <string>
#include <vector>

namespace formation::sim {

/// Levenshtein distance.
std::size_t editDistance(const std::string& a, const std::string& b);

/// " (did you mean 'X'?)" for the closest candidate within a few edits, or "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

/// How the text of a number reads (parseNumber).
enum class NumberText { ok, not_a_number, not_finite };

/// The one reader of a decimal number's text, shared by the YAML reader (every number key) and
/// the series files (every CSV field): the whole of `text` as a decimal floating-point number
/// (an optional sign, '+' too; digits with an optional point; an optional exponent), correctly
/// rounded. A value beyond the range of a double (1e400) and an infinity or NaN spelt in any
/// way (inf, nan, .inf, .nan) are not_finite; a finite decimal that underflows (1e-400, below
/// the smallest subnormal double) is read as the double it rounds to (0, or a subnormal), as
/// IEEE 754 arithmetic does. Anything else (empty, spaces, hex, trailing text) is not_a_number.
NumberText parseNumber(const std::string& text, double& v);

/// Parses the whole of `s` as a decimal integer; false if it is not one.
bool parseLong(const std::string& s, long& v);

/// The longest scenario, batch, formation, schedule or box name: a folder name with room for
/// the staging folder's `.NAME.staging-PID` within the 255 bytes of a file system's name.
constexpr std::size_t kMaxNameLength = 200;

/// `text` with every control character (C0, DEL, the C1 range U+0080-U+009F, and bytes that
/// are not UTF-8) escaped as \xNN (\n, \t, \r, \e as such), so that a message quoting a
/// user's value cannot drive the terminal (ESC sequences, BEL) or break the one-line format.
std::string printable(const std::string& text);

/// `text` shortened to at most `max` characters in the middle ("first...last"), for messages
/// that quote a path or a long value.
std::string shortened(const std::string& text, std::size_t max = 240);

/// A name of letters, digits, '_' and '-' (scenario and batch names: folder names). Linear in
/// the length: no regex on user text (std::regex recurses per character and overflows the stack).
bool isPlainName(const std::string& s);

/// Words of letters, digits and '_' joined by '.', e.g. gains.rbf.a (linear, no regex).
bool isDottedKey(const std::string& s);

/// Appends `x` in shortest round-trip form (empty for NaN when `nan_empty`).
void appendNumber(std::string& out, double x, bool nan_empty = false);

/// Shortest decimal string that reads back to exactly `x`, as a YAML float (1 -> "1.0",
/// NaN -> ".nan", infinities ".inf" and "-.inf").
std::string formatDouble(double x);

/// FNV-1a 64 as 16 hex digits (the batch's identity, the digest of an input file's bytes).
std::string fnv1a64Hex(const std::string& data);

/// `text` cut at each `sep`: n separators give n + 1 parts, the empty ones kept
/// (splitAt("gains..a", '.') is gains, "", a; splitAt("", '.') is one empty part).
std::vector<std::string> splitAt(const std::string& text, char sep);

/// The bytes of the file at `path`; std::runtime_error `cannot read PATH` when it cannot be opened.
std::string readFileText(const std::string& path);

/// The items joined with `sep`.
std::string join(const std::vector<std::string>& items, const char* sep = ", ");

}  // namespace formation::sim
