#include "dmoe/core/ordered_json.h"

namespace dmoe {

std::string dump_json(const Json& j, bool pretty) {
  return j.dump(pretty ? 2 : -1, ' ', false, Json::error_handler_t::replace);
}

}  // namespace dmoe
