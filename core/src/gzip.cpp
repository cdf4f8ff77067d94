// gzip inflate/deflate with libdeflate (whole-buffer API), see gzip.h.
//
// libdeflate needs the whole output buffer up front. The gzip trailer's ISIZE
// (uncompressed size mod 2^32, RFC 1952 §2.3.1) is used as the first guess,
// but never trusted: on "insufficient space" the buffer grows (x2) up to the
// caller's max_out and to what DEFLATE can produce at all from the input
// (at most ~1032:1, RFC 1951 block limits), so a lying trailer or a bomb
// can neither exhaust memory nor loop forever.
#include "dmoe/core/gzip.h"

#include <libdeflate.h>

#include <algorithm>
#include <cstring>
#include <memory>

#include "dmoe/core/error.h"

namespace dmoe {
namespace {

struct DecompressorFree {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};
struct CompressorFree {
  void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
};

libdeflate_decompressor* thread_decompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorFree> d(libdeflate_alloc_decompressor());
  if (!d) throw std::bad_alloc();
  return d.get();
}

constexpr std::size_t kGzipMinMember = 18;  // 10-byte header + empty deflate (2) + 8-byte trailer
constexpr std::uint64_t kMaxDeflateRatio = 1032;

[[noreturn]] void gzip_error(std::string_view source, const std::string& msg) {
  throw Error(ExitCode::kDataErr, std::string(source), "gzip", msg);
}

std::uint32_t read_le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

}  // namespace

bool is_gzip(std::string_view data) {
  return data.size() >= 2 && static_cast<unsigned char>(data[0]) == 0x1f &&
         static_cast<unsigned char>(data[1]) == 0x8b;
}

void gunzip_into(std::string_view gz, std::string_view source, std::string& out, std::uint64_t max_out) {
  // `out` is not cleared first: resizing it to about its previous size (the
  // next frame of a clip) then costs no zero-fill.
  if (gz.empty() || !is_gzip(gz)) {
    out.clear();
    gzip_error(source, gz.empty() ? "empty input, not a gzip stream" : "not a gzip stream (bad magic bytes)");
  }
  libdeflate_decompressor* d = thread_decompressor();
  const auto* base = reinterpret_cast<const unsigned char*>(gz.data());
  // ISIZE of the last member: exact for the usual single-member file.
  const std::uint64_t isize_hint = gz.size() >= 4 ? read_le32(base + gz.size() - 4) : 0;

  std::size_t in_pos = 0;
  std::size_t out_pos = 0;
  int member = 0;
  while (in_pos < gz.size()) {
    const std::size_t remaining = gz.size() - in_pos;
    if (member > 0 && !is_gzip(gz.substr(in_pos))) {
      out.clear();
      gzip_error(source, "trailing garbage after gzip member " + std::to_string(member) + " at byte " +
                             std::to_string(in_pos));
    }
    if (remaining < kGzipMinMember) {
      out.clear();
      gzip_error(source, "truncated gzip stream: " + std::to_string(remaining) + " bytes at byte " +
                             std::to_string(in_pos) + " cannot hold a member");
    }
    const std::uint64_t room = max_out - std::min<std::uint64_t>(out_pos, max_out);
    const std::uint64_t ratio_cap = kMaxDeflateRatio * remaining + 4096;
    const std::uint64_t limit = std::min(room, ratio_cap);
    std::uint64_t avail = std::min<std::uint64_t>(std::max<std::uint64_t>(isize_hint, 1), limit);
    for (;;) {
      out.resize(out_pos + static_cast<std::size_t>(avail));
      std::size_t in_used = 0, out_used = 0;
      const libdeflate_result r = libdeflate_gzip_decompress_ex(d, base + in_pos, remaining, out.data() + out_pos,
                                                                static_cast<std::size_t>(avail), &in_used, &out_used);
      if (r == LIBDEFLATE_SUCCESS) {
        out_pos += out_used;
        in_pos += in_used;
        break;
      }
      if (r == LIBDEFLATE_INSUFFICIENT_SPACE) {
        if (avail >= limit) {
          out.clear();
          if (limit == room) {
            gzip_error(source, "inflated size exceeds the limit of " + std::to_string(max_out) + " bytes");
          }
          gzip_error(source, "corrupt gzip stream (member " + std::to_string(member + 1) +
                                 " inflates beyond what DEFLATE allows)");
        }
        avail = std::min<std::uint64_t>(limit, std::max<std::uint64_t>(avail * 2, 1 << 16));
        continue;
      }
      out.clear();
      gzip_error(source, "corrupt or truncated gzip stream (member " + std::to_string(member + 1) + " at byte " +
                             std::to_string(in_pos) + ")");
    }
    ++member;
  }
  out.resize(out_pos);
}

std::string gunzip(std::string_view gz, std::string_view source, std::uint64_t max_out) {
  std::string out;
  gunzip_into(gz, source, out, max_out);
  return out;
}

std::string gzip_compress(std::string_view data, int level) {
  if (level < 0 || level > 12) {
    throw Error(ExitCode::kSoftware, "", "gzip", "compression level " + std::to_string(level) + " is not in 0..12");
  }
  std::unique_ptr<libdeflate_compressor, CompressorFree> c(libdeflate_alloc_compressor(level));
  if (!c) throw std::bad_alloc();
  std::string out;
  out.resize(libdeflate_gzip_compress_bound(c.get(), data.size()));
  const std::size_t n = libdeflate_gzip_compress(c.get(), data.data(), data.size(), out.data(), out.size());
  if (n == 0) throw Error(ExitCode::kSoftware, "", "gzip", "compression failed");
  out.resize(n);
  return out;
}

}  // namespace dmoe
