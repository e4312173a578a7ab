// libFuzzer target: the record reader behind --resume and merge (parse_records, records_io.cpp)
// and the canonical ordering that checks conflicting records. A record that parses must
// round-trip through to_json_line exactly.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "swarmform/experiments/records_io.hpp"
#include "swarmform/reports/run_record.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace swarmform::experiments;
  try {
    RecordsFile f =
        parse_records(std::string(reinterpret_cast<const char*>(data), size), "fuzz.jsonl");
    for (const RunRecord& r : f.records) {
      const RunRecord back = parse_json_line(to_json_line(r));
      if (!swarmform::reports::same_result(r, back) || back.campaign_seed != r.campaign_seed)
        std::abort();  // a record must survive a write and a read unchanged
    }
    (void)canonical(std::move(f.records));
  } catch (const std::runtime_error&) {
    // the expected way to refuse an input
  }
  return 0;
}
