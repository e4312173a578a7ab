// libFuzzer target: the CSV reader of `orca` and `assign` (experiments/src/csv.cpp), including
// the number and integer conversions of every cell. Bad input must throw std::runtime_error.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "swarmform/experiments/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using swarmform::experiments::CsvTable;
  try {
    const CsvTable t =
        CsvTable::parse(std::string(reinterpret_cast<const char*>(data), size), "fuzz.csv");
    for (const char* name : {"scene", "instance", "n", "px"}) (void)t.find_column(name);
    for (std::size_t r = 0; r < t.rows(); ++r)
      for (std::size_t c = 0; c < t.columns(); ++c) {
        try {
          (void)t.number(r, c);
        } catch (const std::runtime_error&) {
        }
        try {
          (void)t.integer(r, c);
        } catch (const std::runtime_error&) {
        }
      }
  } catch (const std::runtime_error&) {
    // the expected way to refuse an input
  }
  return 0;
}
