// The lenient JSON reader (core/json.h): parse, walk every value through the
// accessors, and reparse into a reused Document (the readers' hot path).
#include <cmath>

#include "dmoe/core/json.h"
#include "fuzz_support.h"

namespace {

std::size_t walk(dmoe::json::Value v, std::size_t depth) {
  using dmoe::json::Type;
  std::size_t n = 1;
  switch (v.type()) {
    case Type::kBool:
      n += v.as_bool();
      break;
    case Type::kNumber:
      n += static_cast<std::size_t>(v.as_int64() & 1) + std::isnan(v.as_double());
      break;
    case Type::kString:
      n += v.as_string().size();
      break;
    case Type::kArray:
      for (std::size_t i = 0; i < v.size(); ++i) n += walk(v.at(i), depth + 1);
      break;
    case Type::kObject:
      for (std::size_t i = 0; i < v.size(); ++i) {
        n += v.key_at(i).size() + walk(v.value_at(i), depth + 1);
        if (!v.find(v.key_at(i)).valid()) std::abort();  // a member's key finds a member
      }
      break;
    case Type::kNull:
      break;
  }
  if (depth > 256) std::abort();  // ParseOptions::max_depth
  return n;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = dmoe::fuzz::input(data, size);
  static dmoe::json::Document reused;
  dmoe::fuzz::refuse_ok([&] {
    const dmoe::json::Document doc = dmoe::json::Document::parse(text, "fuzz.json");
    walk(doc.root(), 0);
    (void)doc.node_count();
  });
  dmoe::fuzz::refuse_ok([&] {
    reused.reparse(text, "fuzz.json", dmoe::json::ParseOptions{.max_depth = 16});
    walk(reused.root(), 0);
  });
  return 0;
}
