// Base64 (RFC 4648, standard alphabet, '=' padding), for pictures embedded in
// self-contained HTML pages as data: URIs.
#pragma once

#include <string>
#include <string_view>

namespace dmoe {

std::string base64_encode(std::string_view bytes);

}  // namespace dmoe
