#include "text.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace formation::sim {

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] =
          std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string didYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  if (word.size() > 64) return "";  // no key is that long; and editDistance is quadratic
  std::string best;
  std::size_t best_d = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best.empty() ? "" : " (did you mean '" + best + "'?)";
}

std::string printable(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const auto hex = [&out](unsigned char c) {
    static const char digits[] = "0123456789abcdef";
    out += "\\x";
    out += digits[c >> 4];
    out += digits[c & 15];
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
      continue;
    }
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    if (c == '\t') {
      out += "\\t";
      continue;
    }
    if (c == '\r') {
      out += "\\r";
      continue;
    }
    if (c == 0x1b) {
      out += "\\e";
      continue;
    }
    if (c < 0x80) {
      hex(c);
      continue;
    }
    // UTF-8: a lead byte and its continuation bytes, kept unless it encodes a C1 control.
    std::size_t len = c >= 0xf0 && c < 0xf5 ? 4 : c >= 0xe0 ? 3 : c >= 0xc2 && c < 0xe0 ? 2 : 0;
    if (c >= 0xf5) len = 0;
    bool valid = len > 0 && i + len <= text.size();
    for (std::size_t k = 1; valid && k < len; ++k)
      valid = (static_cast<unsigned char>(text[i + k]) & 0xc0) == 0x80;
    if (valid && len == 2 && c == 0xc2 && static_cast<unsigned char>(text[i + 1]) < 0xa0)
      valid = false;  // U+0080-U+009F
    if (!valid) {
      hex(c);
      continue;
    }
    out.append(text, i, len);
    i += len - 1;
  }
  return out;
}

std::string shortened(const std::string& text, std::size_t max) {
  if (text.size() <= max || max < 8) return text;
  const std::size_t head = (max - 3) * 2 / 3, tail = max - 3 - head;
  return text.substr(0, head) + "..." + text.substr(text.size() - tail);
}

NumberText parseNumber(const std::string& text, double& v) {
  // YAML's spellings of the infinities and NaN (yaml-cpp reads them as numbers).
  static const char* const yaml_special[] = {".inf",  ".Inf",  ".INF",  "+.inf", "+.Inf", "+.INF",
                                             "-.inf", "-.Inf", "-.INF", ".nan",  ".NaN",  ".NAN"};
  for (const char* w : yaml_special)
    if (text == w) return NumberText::not_finite;
  const char* first = text.data();
  const char* const end = first + text.size();
  if (text.size() > 1 && text[0] == '+' && text[1] != '-')
    ++first;  // "+1.5" (from_chars takes no '+')
  double x = 0;
  const auto r = std::from_chars(first, end, x);
  if (text.empty() || r.ec == std::errc::invalid_argument || r.ptr != end)
    return NumberText::not_a_number;
  if (r.ec == std::errc::result_out_of_range) {
    // Beyond the range (1e400) or below the smallest subnormal (1e-400): strtod tells which,
    // and rounds an underflow to its double (the text is a valid number: from_chars read it all).
    const std::string copy(first, end);
    x = std::strtod(copy.c_str(), nullptr);
    if (std::isinf(x)) return NumberText::not_finite;
  }
  if (!std::isfinite(x)) return NumberText::not_finite;
  v = x;
  return NumberText::ok;
}

bool parseLong(const std::string& s, long& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool isPlainName(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
          c == '-'))
      return false;
  return true;
}

bool isDottedKey(const std::string& s) {
  bool word_started = false;
  for (char c : s) {
    if ((c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_') {
      word_started = true;
    } else if (c == '.' && word_started) {
      word_started = false;
    } else {
      return false;
    }
  }
  return word_started;
}

std::string fnv1a64Hex(const std::string& data) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : data) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? sep : "") + items[i];
  return out;
}

void appendNumber(std::string& out, double x, bool nan_empty) {
  if (std::isnan(x)) {
    if (!nan_empty) out += "nan";
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  out.append(buf, r.ptr);
}

std::string formatDouble(double x) {
  if (std::isnan(x)) return ".nan";
  if (std::isinf(x)) return x > 0 ? ".inf" : "-.inf";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  std::string s(buf, r.ptr);
  // Keep it a YAML float (1 -> 1.0) unless it has an exponent or a point already.
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::vector<std::string> splitAt(const std::string& text, char sep) {
  std::vector<std::string> parts;
  for (std::size_t pos = 0;;) {
    const std::size_t at = text.find(sep, pos);
    parts.push_back(text.substr(pos, at == std::string::npos ? std::string::npos : at - pos));
    if (at == std::string::npos) return parts;
    pos = at + 1;
  }
}

std::string readFileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace formation::sim
