#include "npy.hpp"

#include <cstring>
#include <limits>
#include <stdexcept>

namespace formation::sim::npy {

static_assert(std::numeric_limits<double>::is_iec559 && sizeof(double) == 8,
              "the npy traces need IEEE 754 doubles");
static_assert(sizeof(std::int32_t) == 4, "the npy traces need 32-bit integers");

namespace {

constexpr char kMagic[] = "\x93NUMPY";  // 6 bytes, then the version 1 0 and the length
constexpr std::size_t kPrefix = 10;     // magic, version, uint16 header length
constexpr std::size_t kAlign = 64;      // numpy.lib.format.ARRAY_ALIGN
constexpr std::size_t kRowDigits = 21;  // numpy.lib.format.GROWTH_AXIS_MAX_DIGITS

std::string dictionary(const std::vector<Field>& fields, unsigned long long rows) {
  std::string d = "{'descr': [";
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const Field& f = fields[k];
    if (f.name.empty() || f.name.find_first_of("'\\\n") != std::string::npos)
      throw std::invalid_argument("npy: the field name '" + f.name + "' cannot be written");
    typeSize(f.type);  // throws for an unknown type
    d += (k ? ", ('" : "('") + f.name + "', '" + f.type + "')";
  }
  const std::string n = std::to_string(rows);
  d += "], 'fortran_order': False, 'shape': (" + n + ",), }";
  d.append(kRowDigits - n.size(), ' ');  // room for any row count (as numpy's writer leaves it)
  return d;
}

}  // namespace

std::size_t typeSize(const std::string& type) {
  if (type == "<i4") return 4;
  if (type == "<f8") return 8;
  if (type.size() >= 3 && type.compare(0, 2, "|S") == 0) {
    std::size_t n = 0;
    for (std::size_t k = 2; k < type.size(); ++k) {
      if (type[k] < '0' || type[k] > '9' || n > 100000)
        throw std::invalid_argument("npy: bad type '" + type + "'");
      n = n * 10 + static_cast<std::size_t>(type[k] - '0');
    }
    if (n >= 1 && type[2] != '0') return n;
  }
  throw std::invalid_argument("npy: bad type '" + type + "'");
}

std::size_t recordSize(const std::vector<Field>& fields) {
  std::size_t n = 0;
  for (const auto& f : fields) n += typeSize(f.type);
  return n;
}

std::string header(const std::vector<Field>& fields, unsigned long long rows) {
  std::string d = dictionary(fields, rows);
  // numpy.lib.format._wrap_header: spaces and '\n' up to a multiple of 64 (a whole 64 when
  // the text ends on a boundary, as numpy does).
  d.append(kAlign - (d.size() + 1 + kPrefix) % kAlign, ' ');
  d += '\n';
  if (d.size() > 65535)
    throw std::invalid_argument("npy: the header is past version 1.0's 65535 bytes");
  std::string h(kMagic, 6);
  h += '\x01';
  h += '\x00';
  h += static_cast<char>(d.size() & 0xff);
  h += static_cast<char>(d.size() >> 8);
  return h + d;
}

std::size_t headerSize(const std::vector<Field>& fields) { return header(fields, 0).size(); }

bool hostIsLittleEndian() {
  const std::uint32_t one = 1;
  unsigned char b[4];
  std::memcpy(b, &one, 4);
  const double x = 1.0;  // 0x3ff0000000000000: the last byte holds 0x3f when little-endian
  unsigned char d[8];
  std::memcpy(d, &x, 8);
  return b[0] == 1 && d[7] == 0x3f && d[0] == 0;
}

// ---- reading a header back ----------------------------------------------------------------

namespace {

struct Reader {
  const std::string& s;
  std::size_t i;
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error("npy header, byte " + std::to_string(i) + ": " + what);
  }
  void spaces() {
    while (i < s.size() && s[i] == ' ') ++i;
  }
  void expect(const char* text) {
    spaces();
    const std::size_t n = std::strlen(text);
    if (s.compare(i, n, text) != 0) fail(std::string("expected ") + text);
    i += n;
  }
  bool accept(const char* text) {
    spaces();
    const std::size_t n = std::strlen(text);
    if (s.compare(i, n, text) != 0) return false;
    i += n;
    return true;
  }
  std::string quoted() {
    spaces();
    if (i >= s.size() || s[i] != '\'') fail("expected a quoted string");
    const std::size_t end = s.find('\'', i + 1);
    if (end == std::string::npos) fail("unterminated string");
    std::string v = s.substr(i + 1, end - i - 1);
    i = end + 1;
    return v;
  }
  unsigned long long integer() {
    spaces();
    unsigned long long v = 0;
    const std::size_t start = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') {
      const auto digit = static_cast<unsigned long long>(s[i++] - '0');
      if (v > (std::numeric_limits<unsigned long long>::max() - digit) / 10)
        fail("the row count is too large");
      v = v * 10 + digit;
    }
    if (i == start) fail("expected an integer");
    return v;
  }
};

}  // namespace

Header parseHeader(const std::string& bytes) {
  if (bytes.size() < kPrefix || bytes.compare(0, 6, kMagic, 6) != 0)
    throw std::runtime_error("npy header: not an npy file (no \\x93NUMPY magic)");
  if (bytes[6] != '\x01' || bytes[7] != '\x00')
    throw std::runtime_error("npy header: not format version 1.0");
  const std::size_t len = static_cast<unsigned char>(bytes[8]) |
                          (static_cast<std::size_t>(static_cast<unsigned char>(bytes[9])) << 8);
  if (bytes.size() < kPrefix + len)
    throw std::runtime_error("npy header: shorter than its stated length");
  if (len == 0 || bytes[kPrefix + len - 1] != '\n')
    throw std::runtime_error("npy header: does not end with a newline");
  const std::string text = bytes.substr(kPrefix, len - 1);
  Header h;
  h.data_offset = kPrefix + len;
  Reader r{text, 0};
  bool descr = false, order = false, shape = false;
  r.expect("{");
  while (!r.accept("}")) {
    const std::string key = r.quoted();
    r.expect(":");
    if (key == "descr" && !descr) {
      descr = true;
      r.expect("[");
      while (!r.accept("]")) {
        r.expect("(");
        Field f;
        f.name = r.quoted();
        r.expect(",");
        f.type = r.quoted();
        r.expect(")");
        try {
          typeSize(f.type);
        } catch (const std::invalid_argument& e) {
          r.fail(e.what());
        }
        h.fields.push_back(f);
        if (!r.accept(",")) {
          r.expect("]");
          break;
        }
      }
      if (h.fields.empty()) r.fail("descr lists no field");
    } else if (key == "fortran_order" && !order) {
      order = true;
      if (r.accept("False"))
        h.fortran_order = false;
      else if (r.accept("True"))
        h.fortran_order = true;
      else
        r.fail("fortran_order: expected True or False");
    } else if (key == "shape" && !shape) {
      shape = true;
      r.expect("(");
      h.rows = r.integer();
      r.expect(",");
      r.expect(")");  // a 1-D array: (N,)
    } else {
      r.fail("unexpected key '" + key + "'");
    }
    if (!r.accept(",")) {
      r.expect("}");
      break;
    }
  }
  r.spaces();
  if (r.i != text.size()) r.fail("text after the dictionary");
  if (!descr || !order || !shape)
    throw std::runtime_error("npy header: descr, fortran_order or shape is missing");
  return h;
}

}  // namespace formation::sim::npy
