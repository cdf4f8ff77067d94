#include "dmoe/dataset/zip_archive.h"

#include <fcntl.h>
#include <libdeflate.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::dataset {
namespace {

// Signatures and fixed record sizes from PKWARE APPNOTE 6.3 (sections 4.3.7,
// 4.3.12, 4.3.14, 4.3.15, 4.3.16).
constexpr std::uint32_t kLocalSig = 0x04034b50;
constexpr std::uint32_t kCentralSig = 0x02014b50;
constexpr std::uint32_t kEocdSig = 0x06054b50;
constexpr std::uint32_t kZip64EocdSig = 0x06064b50;
constexpr std::uint32_t kZip64LocatorSig = 0x07064b50;
constexpr std::size_t kLocalSize = 30;
constexpr std::size_t kCentralSize = 46;
constexpr std::size_t kEocdSize = 22;
constexpr std::size_t kZip64EocdSize = 56;
constexpr std::size_t kZip64LocatorSize = 20;
constexpr std::size_t kMaxComment = 0xFFFF;
constexpr std::uint16_t kZip64ExtraId = 0x0001;
constexpr std::size_t kInChunk = 256 * 1024;

struct DecompressorFree {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};
libdeflate_decompressor* zip_decompressor() {
  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorFree> d(libdeflate_alloc_decompressor());
  if (!d) throw Error(ExitCode::kSoftware, "", "", "libdeflate_alloc_decompressor failed");
  return d.get();
}

std::uint16_t le16(const unsigned char* p) { return static_cast<std::uint16_t>(p[0] | (p[1] << 8)); }
std::uint32_t le32(const unsigned char* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}
std::uint64_t le64(const unsigned char* p) {
  return static_cast<std::uint64_t>(le32(p)) | (static_cast<std::uint64_t>(le32(p + 4)) << 32);
}

}  // namespace

std::string printable_name(std::string_view name) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  out.reserve(name.size());
  for (unsigned char c : name) {
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else if (c == '\\') {
      out += "\\\\";
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
  }
  return out;
}

// ---------------------------------------------------------------- archive

ZipArchive::ZipArchive(const std::filesystem::path& path, const ZipLimits& limits)
    : path_(path.string()), limits_(limits) {
  fd_ = open_regular_file(path_, &file_size_);
  try {
    parse(limits);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

ZipArchive::~ZipArchive() {
  if (fd_ >= 0) ::close(fd_);
}

void ZipArchive::fail(const std::string& field, const std::string& message) const {
  throw Error(ExitCode::kDataErr, path_, field, message);
}

void ZipArchive::pread_exact(std::uint64_t offset, void* dst, std::size_t n, const std::string& field) const {
  if (offset > file_size_ || n > file_size_ - offset) fail(field, "data runs past the end of the file");
  auto* p = static_cast<char*>(dst);
  while (n > 0) {
    const ssize_t got = ::pread(fd_, p, n, static_cast<off_t>(offset));
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(ExitCode::kIoErr, path_, field, std::string("read failed: ") + std::strerror(errno));
    }
    if (got == 0) fail(field, "unexpected end of file");
    p += got;
    n -= static_cast<std::size_t>(got);
    offset += static_cast<std::uint64_t>(got);
  }
}

void ZipArchive::parse(const ZipLimits& limits) {
  const std::string zf = "zip";
  if (file_size_ < kEocdSize)
    fail(zf, "not a zip archive (file too small for an end-of-central-directory record)");

  // End of central directory: the last signature in the final 64 KiB + 22 bytes
  // whose comment fits inside the file.
  const std::uint64_t tail_len = std::min<std::uint64_t>(file_size_, kMaxComment + kEocdSize);
  const std::uint64_t tail_start = file_size_ - tail_len;
  std::vector<unsigned char> tail(tail_len);
  pread_exact(tail_start, tail.data(), tail.size(), zf);
  std::int64_t eocd_rel = -1;
  for (std::int64_t i = static_cast<std::int64_t>(tail_len - kEocdSize); i >= 0; --i) {
    const unsigned char* p = tail.data() + i;
    if (le32(p) == kEocdSig && static_cast<std::uint64_t>(i) + kEocdSize + le16(p + 20) <= tail_len) {
      eocd_rel = i;
      break;
    }
  }
  if (eocd_rel < 0) fail(zf, "not a zip archive (no end-of-central-directory record)");
  const unsigned char* e = tail.data() + eocd_rel;
  const std::uint64_t eocd_pos = tail_start + static_cast<std::uint64_t>(eocd_rel);
  std::uint64_t disk = le16(e + 4), cd_disk = le16(e + 6);
  std::uint64_t n_disk = le16(e + 8), n_total = le16(e + 10);
  std::uint64_t cd_size = le32(e + 12), cd_offset = le32(e + 16);
  std::uint64_t cd_end_expected = eocd_pos;  // where the central directory should end

  // ZIP64: a locator right before the EOCD points at the ZIP64 EOCD record,
  // which (without extensible data) sits right before the locator.
  if (eocd_pos >= kZip64LocatorSize) {
    unsigned char loc[kZip64LocatorSize];
    pread_exact(eocd_pos - kZip64LocatorSize, loc, sizeof loc, zf);
    if (le32(loc) == kZip64LocatorSig) {
      const std::uint64_t loc_pos = eocd_pos - kZip64LocatorSize;
      if (loc_pos < kZip64EocdSize) fail(zf, "ZIP64 locator without a ZIP64 end-of-central-directory record");
      const std::uint64_t rec_pos = loc_pos - kZip64EocdSize;
      unsigned char r[kZip64EocdSize];
      pread_exact(rec_pos, r, sizeof r, zf);
      if (le32(r) != kZip64EocdSig) fail(zf, "bad ZIP64 end-of-central-directory signature");
      disk = le32(r + 16);
      cd_disk = le32(r + 20);
      n_disk = le64(r + 24);
      n_total = le64(r + 32);
      cd_size = le64(r + 40);
      cd_offset = le64(r + 48);
      cd_end_expected = rec_pos;
    }
  }
  if (disk != 0 || cd_disk != 0 || n_disk != n_total) fail(zf, "multi-disk archives are not supported");
  if (n_total > limits.max_entries)
    fail(zf, "archive declares " + std::to_string(n_total) + " entries, above the limit of " +
                 std::to_string(limits.max_entries));
  if (cd_size > limits.max_central_directory) fail(zf, "central directory is too large");
  if (cd_size > cd_end_expected || cd_offset > cd_end_expected - cd_size)
    fail(zf, "central directory offset/size point outside the file");
  // Data prepended to the archive (self-extractors) shifts every offset.
  const std::uint64_t base = cd_end_expected - cd_size - cd_offset;
  cd_start_ = base + cd_offset;

  std::vector<unsigned char> cd(cd_size);
  pread_exact(cd_start_, cd.data(), cd.size(), zf);
  std::size_t pos = 0;
  std::uint64_t total_declared = 0;
  while (pos < cd.size()) {
    if (cd.size() - pos < kCentralSize || le32(cd.data() + pos) != kCentralSig)
      fail(zf, "corrupt central directory entry " + std::to_string(entries_.size()));
    const unsigned char* c = cd.data() + pos;
    const std::size_t nlen = le16(c + 28), elen = le16(c + 30), clen = le16(c + 32);
    if (cd.size() - pos - kCentralSize < nlen + elen + clen)
      fail(zf, "central directory entry " + std::to_string(entries_.size()) + " runs past the directory");
    ZipEntry ent;
    ent.flags = le16(c + 8);
    ent.method = le16(c + 10);
    ent.crc32 = le32(c + 16);
    ent.compressed_size = le32(c + 20);
    ent.uncompressed_size = le32(c + 24);
    std::uint64_t disk_start = le16(c + 34);
    ent.local_header_offset = le32(c + 42);
    ent.name.assign(reinterpret_cast<const char*>(c + kCentralSize), nlen);
    const std::string field = printable_name(ent.name);

    // ZIP64 extra field: 8-byte values for exactly the fields saturated above.
    const unsigned char* x = c + kCentralSize + nlen;
    std::size_t xl = elen;
    while (xl >= 4) {
      const std::uint16_t id = le16(x), sz = le16(x + 2);
      if (sz > xl - 4) fail(field, "extra field runs past its entry");
      if (id == kZip64ExtraId) {
        const unsigned char* v = x + 4;
        std::size_t left = sz;
        auto take64 = [&](std::uint64_t& dst) {
          if (left < 8) fail(field, "ZIP64 extra field is too short");
          dst = le64(v);
          v += 8;
          left -= 8;
        };
        if (ent.uncompressed_size == 0xFFFFFFFFu) take64(ent.uncompressed_size);
        if (ent.compressed_size == 0xFFFFFFFFu) take64(ent.compressed_size);
        if (ent.local_header_offset == 0xFFFFFFFFu) take64(ent.local_header_offset);
        if (disk_start == 0xFFFF) {
          if (left < 4) fail(field, "ZIP64 extra field is too short");
          disk_start = le32(v);
        }
      }
      x += 4 + sz;
      xl -= 4 + sz;
    }
    if (disk_start != 0) fail(field, "member on another disk (multi-disk archives are not supported)");
    if (entries_.size() >= limits.max_entries) fail(zf, "too many entries");
    if (ent.flags & 0x1) fail(field, "encrypted members are not supported");
    if (ent.method != 0 && ent.method != 8)
      fail(field,
           "unsupported compression method " + std::to_string(ent.method) + " (only stored and deflate)");
    if (ent.method == 0 && ent.compressed_size != ent.uncompressed_size)
      fail(field, "stored member with different compressed and uncompressed sizes");
    if (ent.uncompressed_size > limits.max_member_size)
      fail(field, "member is " + std::to_string(ent.uncompressed_size) +
                      " bytes uncompressed, above the limit of " + std::to_string(limits.max_member_size));
    if (ent.uncompressed_size > limits.ratio_min_size &&
        static_cast<double>(ent.uncompressed_size) >
            limits.max_ratio * static_cast<double>(std::max<std::uint64_t>(ent.compressed_size, 1)))
      fail(field, "compression ratio " +
                      std::to_string(static_cast<double>(ent.uncompressed_size) /
                                     static_cast<double>(std::max<std::uint64_t>(ent.compressed_size, 1))) +
                      " exceeds the limit of " + std::to_string(limits.max_ratio) + " (zip bomb?)");
    total_declared += ent.uncompressed_size;  // each term <= max_member_size: no overflow
    if (total_declared > limits.max_total_size)
      fail(field, "archive declares more than " + std::to_string(limits.max_total_size) +
                      " uncompressed bytes in total");
    if (ent.local_header_offset > cd_offset)
      fail(field, "local header offset points past the central directory");
    ent.local_header_offset += base;
    if (!by_name_.emplace(ent.name, entries_.size()).second) fail(field, "duplicate member name");
    entries_.push_back(std::move(ent));
    pos += kCentralSize + nlen + elen + clen;
  }
  if (n_total != 0xFFFF && entries_.size() != n_total)
    fail(zf, "central directory holds " + std::to_string(entries_.size()) + " entries, the end record says " +
                 std::to_string(n_total));

  // Members must not overlap each other or the central directory (overlapping
  // members are the "non-recursive zip bomb" trick).
  std::vector<const ZipEntry*> by_offset;
  by_offset.reserve(entries_.size());
  for (const auto& en : entries_) by_offset.push_back(&en);
  std::sort(by_offset.begin(), by_offset.end(), [](const ZipEntry* a, const ZipEntry* b) {
    return a->local_header_offset < b->local_header_offset;
  });
  for (std::size_t i = 0; i < by_offset.size(); ++i) {
    const ZipEntry& en = *by_offset[i];
    const std::uint64_t next = i + 1 < by_offset.size() ? by_offset[i + 1]->local_header_offset : cd_start_;
    const std::uint64_t min_len = kLocalSize + en.name.size();
    if (next < en.local_header_offset || next - en.local_header_offset < min_len ||
        next - en.local_header_offset - min_len < en.compressed_size)
      fail(printable_name(en.name), "member data overlaps another member or the central directory");
  }
}

const ZipEntry* ZipArchive::find(std::string_view name) const {
  const auto it = by_name_.find(std::string(name));
  return it == by_name_.end() ? nullptr : &entries_[it->second];
}

std::unique_ptr<ZipMemberReader> ZipArchive::open(std::string_view name) const {
  const ZipEntry* e = find(name);
  if (!e) fail(printable_name(name), "no such member in the archive");
  const std::string field = printable_name(e->name);
  unsigned char h[kLocalSize];
  pread_exact(e->local_header_offset, h, sizeof h, field);
  if (le32(h) != kLocalSig) fail(field, "bad local header signature");
  const std::size_t nlen = le16(h + 26), elen = le16(h + 28);
  if (nlen != e->name.size()) fail(field, "local header name differs from the central directory");
  std::string lname(nlen, '\0');
  pread_exact(e->local_header_offset + kLocalSize, lname.data(), nlen, field);
  if (lname != e->name) fail(field, "local header name differs from the central directory");
  if (le16(h + 8) != e->method) fail(field, "local header method differs from the central directory");
  const std::uint64_t data = e->local_header_offset + kLocalSize + nlen + elen;
  if (data > cd_start_ || e->compressed_size > cd_start_ - data)
    fail(field, "member data runs into the central directory");
  return std::unique_ptr<ZipMemberReader>(new ZipMemberReader(*this, *e, data));
}

BigBuffer ZipArchive::read_whole(std::string_view name) const {
  auto r = open(name);
  const ZipEntry& e = r->entry();
  const std::uint64_t declared = e.uncompressed_size;
  const std::string field = printable_name(e.name);
  // The declared size is bounded before anything is allocated: by
  // max_member_size (checked when the directory was parsed), by the file size
  // for stored members and by max_ratio x the compressed size for deflated ones.
  if (declared > limits_.ratio_min_size &&
      static_cast<double>(declared) >
          limits_.max_ratio * static_cast<double>(std::max<std::uint64_t>(e.compressed_size, 1)))
    fail(field,
         "compression ratio exceeds the limit of " + std::to_string(limits_.max_ratio) + " (zip bomb?)");
  if (declared >= std::numeric_limits<std::size_t>::max() / 2)
    fail(field, "member too large for this machine");
  // One spare byte: a stream that inflates beyond its declared size is caught
  // instead of silently filling the buffer exactly.
  BigBuffer out(static_cast<std::size_t>(declared) + 1);
  if (e.method == 8) {
    // One call of libdeflate (about twice zlib's streaming speed).
    const std::uint64_t total = inflated_total_.fetch_add(declared) + declared;
    if (total > limits_.max_total_size)
      fail(field,
           "archive inflates beyond the total limit of " + std::to_string(limits_.max_total_size) + " bytes");
    BigBuffer in(static_cast<std::size_t>(e.compressed_size));
    pread_exact(r->next_in_offset_, in.data(), in.size(), field);
    std::size_t got = 0;
    const libdeflate_result res = libdeflate_deflate_decompress_ex(zip_decompressor(), in.data(), in.size(),
                                                                   out.data(), out.size(), nullptr, &got);
    if (res == LIBDEFLATE_BAD_DATA) fail(field, "corrupt deflate data");
    if (res == LIBDEFLATE_INSUFFICIENT_SPACE || got > declared)
      fail(field, "inflates beyond its declared size of " + std::to_string(declared) + " bytes (zip bomb?)");
    if (res != LIBDEFLATE_SUCCESS) fail(field, "truncated deflate stream");
    if (got != declared)
      fail(field, "truncated: inflated to " + std::to_string(got) + " bytes, the header declares " +
                      std::to_string(declared));
    out.truncate(got);
    if (libdeflate_crc32(0, out.data(), out.size()) != e.crc32)
      fail(field, "CRC-32 mismatch (data is corrupt)");
    return out;
  }
  // Stored: the member reader checks size and CRC-32 as it goes.
  std::size_t got = 0;
  for (;;) {
    const std::size_t k = r->read(out.data() + got, out.size() - got);
    if (k == 0) break;
    got += k;
  }
  out.truncate(got);
  return out;
}

std::string ZipArchive::read(std::string_view name) const { return std::string(read_whole(name).view()); }

// ---------------------------------------------------------------- member reader

struct ZipMemberReader::Inflater {
  z_stream s{};
  bool init = false;
  ~Inflater() {
    if (init) inflateEnd(&s);
  }
};

ZipMemberReader::ZipMemberReader(const ZipArchive& zip, const ZipEntry& entry, std::uint64_t data_offset)
    : zip_(&zip), entry_(&entry), next_in_offset_(data_offset), in_left_(entry.compressed_size) {
  crc_ = static_cast<std::uint32_t>(crc32(0L, Z_NULL, 0));
  if (entry.method == 8) {
    z_ = std::make_unique<Inflater>();
    if (inflateInit2(&z_->s, -MAX_WBITS) != Z_OK) fail("zlib inflateInit2 failed");
    z_->init = true;
    inbuf_.resize(
        static_cast<std::size_t>(std::min<std::uint64_t>(kInChunk, std::max<std::uint64_t>(in_left_, 1))));
  }
}

ZipMemberReader::~ZipMemberReader() = default;

void ZipMemberReader::fail(const std::string& message) const {
  throw Error(ExitCode::kDataErr, zip_->path_, printable_name(entry_->name), message);
}

void ZipMemberReader::fill_input() {
  const std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(in_left_, inbuf_.size()));
  zip_->pread_exact(next_in_offset_, inbuf_.data(), k, printable_name(entry_->name));
  next_in_offset_ += k;
  in_left_ -= k;
  z_->s.next_in = inbuf_.data();
  z_->s.avail_in = static_cast<uInt>(k);
}

void ZipMemberReader::finish() {
  done_ = true;
  if (produced_ != entry_->uncompressed_size)
    fail("truncated: inflated to " + std::to_string(produced_) + " bytes, the header declares " +
         std::to_string(entry_->uncompressed_size));
  if (crc_ != entry_->crc32) fail("CRC-32 mismatch (data is corrupt)");
}

std::size_t ZipMemberReader::read(char* dst, std::size_t n) {
  if (done_ || n == 0) return 0;
  const std::uint64_t declared = entry_->uncompressed_size;
  std::size_t got = 0;
  if (entry_->method == 0) {
    got = static_cast<std::size_t>(std::min<std::uint64_t>(n, declared - produced_));
    if (got) {
      zip_->pread_exact(next_in_offset_, dst, got, printable_name(entry_->name));
      next_in_offset_ += got;
      in_left_ -= got;
      consumed_ += got;
    }
  } else {
    // At most one byte beyond the declared size may appear before we fail.
    const std::uint64_t room = declared - produced_ + 1;
    const std::size_t want =
        static_cast<std::size_t>(std::min<std::uint64_t>({n, room, std::numeric_limits<uInt>::max()}));
    z_stream& s = z_->s;
    s.next_out = reinterpret_cast<Bytef*>(dst);
    s.avail_out = static_cast<uInt>(want);
    while (s.avail_out == want && !stream_end_) {
      if (s.avail_in == 0 && in_left_ > 0) fill_input();
      const uInt before_in = s.avail_in;
      const int ret = inflate(&s, Z_NO_FLUSH);
      consumed_ += before_in - s.avail_in;
      if (ret == Z_STREAM_END) {
        stream_end_ = true;
      } else if (ret == Z_BUF_ERROR) {
        if (s.avail_in == 0 && in_left_ == 0) fail("truncated deflate stream");
      } else if (ret != Z_OK) {
        fail(std::string("corrupt deflate data (") + (s.msg ? s.msg : "zlib error") + ")");
      }
    }
    got = want - s.avail_out;
  }
  produced_ += got;
  if (produced_ > declared)
    fail("inflates beyond its declared size of " + std::to_string(declared) + " bytes (zip bomb?)");
  const ZipLimits& lim = zip_->limits_;
  if (produced_ > lim.ratio_min_size &&
      static_cast<double>(produced_) >
          lim.max_ratio * static_cast<double>(std::max<std::uint64_t>(consumed_, 1)))
    fail("compression ratio exceeds the limit of " + std::to_string(lim.max_ratio) + " (zip bomb?)");
  const std::uint64_t total = zip_->inflated_total_.fetch_add(got) + got;
  if (total > lim.max_total_size)
    fail("archive inflates beyond the total limit of " + std::to_string(lim.max_total_size) + " bytes");
  if (got) crc_ = static_cast<std::uint32_t>(crc32_z(crc_, reinterpret_cast<const Bytef*>(dst), got));
  if (entry_->method == 0 ? produced_ == declared : stream_end_) finish();
  return got;
}

}  // namespace dmoe::dataset
