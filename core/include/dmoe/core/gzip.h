// gzip (RFC 1952) inflate and deflate with libdeflate. Python's gzip module
// writes one member; concatenated members are accepted too.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace dmoe {

// Inflates a whole .gz buffer. `source` names the file in errors. Output above
// `max_out` bytes is an error (a gzip bomb never exhausts memory).
// Throws Error(kDataErr) on a truncated or corrupt stream.
std::string gunzip(std::string_view gz, std::string_view source,
                   std::uint64_t max_out = std::uint64_t{1} << 30);

// Same, reusing `out`'s capacity (hot path for per-frame ingest).
void gunzip_into(std::string_view gz, std::string_view source, std::string& out,
                 std::uint64_t max_out = std::uint64_t{1} << 30);

// Compresses `data` as one gzip member at `level` (1..12, libdeflate scale).
std::string gzip_compress(std::string_view data, int level = 6);

// True when `data` starts with the gzip magic bytes.
bool is_gzip(std::string_view data);

}  // namespace dmoe
