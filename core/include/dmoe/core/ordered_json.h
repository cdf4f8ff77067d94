// The JSON values that stages build and write: summaries printed on stdout,
// manifests, records, configs. nlohmann::ordered_json (members keep their
// insertion order, so the files and summaries have a fixed key order), without
// the command-line parser: library headers return Json from here and only the
// code that parses command lines includes core/cli.h (CLI11).
//
// Reading files goes through the faster json.h (json::Document); a
// Json::parse is for small files written by this tool.
#pragma once

#include <nlohmann/json.hpp>
#include <string>

namespace dmoe {

using Json = nlohmann::ordered_json;

// `j` as one JSON document: indented by 2 when `pretty`, compact otherwise;
// invalid UTF-8 in strings is replaced by U+FFFD instead of throwing. No
// trailing newline.
std::string dump_json(const Json& j, bool pretty = true);

}  // namespace dmoe
