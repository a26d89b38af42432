#pragma once
// NumPy's .npy format, version 1.0 (numpy.lib.format), for the binary traces of
// `formation_sim --format npy`: a 1-D array of packed records, one field a CSV column.
//
//   "\x93NUMPY" 1 0 <uint16 LE header length> "{'descr': [...], 'fortran_order': False, 'shape': (N,), }"
//   spaces and '\n' so that the whole header is a multiple of 64 bytes, then N records.
//
// The header is laid out as numpy's own writer lays it out (numpy >= 1.24: 21 columns kept free
// for the row count), so that its length depends only on the fields, never on N: the size of a
// file is known exactly before it is written (the --max-output budget), and N can be filled
// in once the rows are counted.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace formation::sim::npy {

/// One field of a record: its name and its NumPy type string: "|S<n>" (n bytes, NUL padded),
/// "<i4" or "<f8" (little-endian).
struct Field {
  std::string name;
  std::string type;
};

/// The bytes a field of `type` takes ("|S8": 8, "<i4": 4, "<f8": 8); throws std::invalid_argument
/// for another type.
std::size_t typeSize(const std::string& type);

/// The bytes of one record (packed: the sum of the fields' sizes).
std::size_t recordSize(const std::vector<Field>& fields);

/// The whole header (magic, version 1.0, length, dictionary, padding): a multiple of 64 bytes
/// whose length does not depend on `rows`. Throws std::invalid_argument for a field name that
/// needs escaping (a quote or a backslash) or a header past version 1.0's 65535 bytes.
std::string header(const std::vector<Field>& fields, unsigned long long rows);

/// header(fields, rows).size() for any rows.
std::size_t headerSize(const std::vector<Field>& fields);

/// What a header says (parseHeader).
struct Header {
  std::vector<Field> fields;
  bool fortran_order = false;
  unsigned long long rows = 0;
  std::size_t data_offset = 0;  ///< the header's length: the first record starts here
};

/// Reads back a version 1.0 header of a 1-D structured array as header() writes it (the
/// dictionary's keys in any order, any padding); throws std::runtime_error saying what is wrong.
Header parseHeader(const std::string& bytes);

/// This host stores integers and doubles little-endian (the records are written as they lie in
/// memory, so the npy traces are refused elsewhere).
bool hostIsLittleEndian();

}  // namespace formation::sim::npy
