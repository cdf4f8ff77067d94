// Leaderboard route XML (dataset/include/dmoe/dataset/route_file.h) and the
// weather presets XML (weather_presets.h): parse, look up, summarise.
#include "dmoe/dataset/route_file.h"
#include "dmoe/dataset/weather_presets.h"
#include "fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace dmoe::dataset;
  const std::string xml = dmoe::fuzz::input(data, size);
  dmoe::fuzz::refuse_ok([&] {
    const RouteFile f = RouteFile::parse(xml, "fuzz.xml");
    for (const Route& r : f.routes()) {
      if (f.find(r.id) == nullptr) std::abort();
      (void)f.scenario_type(r.id);
    }
    (void)json_summary(f);
  });
  dmoe::fuzz::refuse_ok([&] { (void)WeatherPresets::parse(xml, "weather.xml"); });
  return 0;
}
