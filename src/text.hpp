#pragma once
// Small text helpers shared by the scenario and batch loaders' error messages.
#include <string>
#include <vector>

namespace formation::sim {

/// Levenshtein distance.
std::size_t editDistance(const std::string& a, const std::string& b);

/// " (did you mean 'X'?)" for the closest candidate within a few edits, or "".
std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates);

/// Parses the whole of `s` as a decimal integer; false if it is not one.
bool parseLong(const std::string& s, long& v);

/// A name of letters, digits, '_' and '-' (scenario and batch names: folder names). Linear in
/// the length: no regex on user text (std::regex recurses per character and overflows the stack).
bool isPlainName(const std::string& s);

/// Words of letters, digits and '_' joined by '.', e.g. gains.rbf.a (linear, no regex).
bool isDottedKey(const std::string& s);

/// The items joined with `sep`.
std::string join(const std::vector<std::string>& items, const char* sep = ", ");

}  // namespace formation::sim
