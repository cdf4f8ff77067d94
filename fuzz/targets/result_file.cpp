// Leaderboard result files (eval/include/dmoe/eval/result_file.h): checkpoint
// and merged.json parsing, then the per-record checks and the Driving Score
// over the records, as `dmoe eval bench2drive` runs them.
#include "dmoe/eval/result_file.h"
#include "dmoe/eval/driving_score.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::eval;
  dmoe::fuzz::refuse_ok([&] {
    const std::optional<ResultFile> f =
        ResultFile::parse_if_result(dmoe::fuzz::input(data, size), "fuzz.json");
    if (!f) return;
    std::vector<const RouteRecord*> records;
    Warnings warnings;
    for (const RouteRecord& r : f->records()) {
      records.push_back(&r);
      (void)is_success(r);
      (void)failure_reason(r.status);
      (void)check_penalty(r);
      (void)check_record(r, warnings);
      (void)r.infraction_total();
      for (std::size_t i = 0; i < kInfractionCount; ++i) (void)r.list(static_cast<Infraction>(i));
    }
    (void)compute_driving_score(records);
  });
  return 0;
}
