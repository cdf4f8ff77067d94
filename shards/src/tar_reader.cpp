#include "dmoe/shards/tar_reader.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

namespace dmoe::shards {
namespace {

constexpr std::size_t kBlock = 512;
constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

std::string field_string(const char* p, std::size_t n) {
  std::size_t len = 0;
  while (len < n && p[len] != '\0') ++len;
  return std::string(p, len);
}

// Octal number of a header field (leading spaces, NUL/space terminated).
bool parse_octal(const char* p, std::size_t n, std::uint64_t& out) {
  std::size_t i = 0;
  while (i < n && p[i] == ' ') ++i;
  std::uint64_t v = 0;
  for (; i < n && p[i] >= '0' && p[i] <= '7'; ++i) {
    if (v > (std::uint64_t{1} << 60)) return false;
    v = v * 8 + static_cast<std::uint64_t>(p[i] - '0');
  }
  for (; i < n; ++i)
    if (p[i] != ' ' && p[i] != '\0') return false;
  out = v;  // an empty field reads as 0, as tar implementations do
  return true;
}

bool all_zero(const char* p, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (p[i] != 0) return false;
  return true;
}

// Why `name` is unsafe to extract: absolute, or with a '..' component.
std::string unsafe_name(const std::string& name) {
  if (name.empty()) return "empty member name";
  if (name.front() == '/') return "absolute member path";
  std::size_t start = 0;
  while (start <= name.size()) {
    std::size_t end = name.find('/', start);
    if (end == std::string::npos) end = name.size();
    if (name.compare(start, end - start, "..") == 0) return "member path with a '..' component";
    start = end + 1;
  }
  return {};
}

}  // namespace

TarReader::TarReader(const std::filesystem::path& path, TarReaderOptions options)
    : path_(path.string()), opt_(options) {
  fd_ = open_regular_file(path_, &file_size_);
}

TarReader::~TarReader() {
  if (fd_ >= 0) ::close(fd_);
}

void TarReader::fail(const std::string& field, const std::string& message) const {
  throw Error(ExitCode::kDataErr, path_, field, message);
}

void TarReader::read_exact(char* dst, std::size_t n, const std::string& what) {
  while (n > 0) {
    if (buf_pos_ == buf_.size()) {
      // Large reads bypass the buffer.
      if (n >= kBufferBytes) {
        const ssize_t got = ::read(fd_, dst, n);
        if (got < 0) {
          if (errno == EINTR) continue;
          throw Error(ExitCode::kIoErr, path_, what, std::string("read failed: ") + std::strerror(errno));
        }
        if (got == 0) fail(what, "truncated archive (ends at byte " + std::to_string(pos_) + ")");
        if (opt_.hash) sha_.update(dst, static_cast<std::size_t>(got));
        dst += got;
        n -= static_cast<std::size_t>(got);
        pos_ += static_cast<std::uint64_t>(got);
        continue;
      }
      buf_.resize(kBufferBytes);
      ssize_t got;
      do {
        got = ::read(fd_, buf_.data(), buf_.size());
      } while (got < 0 && errno == EINTR);
      if (got < 0)
        throw Error(ExitCode::kIoErr, path_, what, std::string("read failed: ") + std::strerror(errno));
      buf_.resize(static_cast<std::size_t>(got));
      buf_pos_ = 0;
      if (got == 0) fail(what, "truncated archive (ends at byte " + std::to_string(pos_) + ")");
      if (opt_.hash) sha_.update(buf_.data(), buf_.size());
    }
    const std::size_t take = std::min(n, buf_.size() - buf_pos_);
    std::memcpy(dst, buf_.data() + buf_pos_, take);
    buf_pos_ += take;
    dst += take;
    n -= take;
    pos_ += take;
  }
}

void TarReader::skip_bytes(std::uint64_t n, const std::string& what) {
  const std::uint64_t in_buf = std::min<std::uint64_t>(n, buf_.size() - buf_pos_);
  buf_pos_ += static_cast<std::size_t>(in_buf);
  pos_ += in_buf;
  n -= in_buf;
  if (n == 0) return;
  if (opt_.hash) {  // every byte must pass through the hash
    std::string scratch(static_cast<std::size_t>(std::min<std::uint64_t>(n, kBufferBytes)), '\0');
    while (n > 0) {
      const std::size_t take = static_cast<std::size_t>(std::min<std::uint64_t>(n, scratch.size()));
      read_exact(scratch.data(), take, what);
      n -= take;
    }
    return;
  }
  if (pos_ + n > file_size_) fail(what, "truncated archive (member data runs past the end of the file)");
  if (::lseek(fd_, static_cast<off_t>(pos_ + n), SEEK_SET) < 0)
    throw Error(ExitCode::kIoErr, path_, what, std::string("seek failed: ") + std::strerror(errno));
  pos_ += n;
  buf_.clear();
  buf_pos_ = 0;
}

bool TarReader::next(TarMember& member) {
  if (at_end_) return false;
  if (pending_ + pending_pad_ > 0) skip();
  for (;;) {
    if (pos_ == file_size_ && buf_pos_ == buf_.size()) {
      if (opt_.require_end_marker) fail("end of archive", "truncated archive: no end-of-archive marker");
      at_end_ = true;
      return false;
    }
    const std::string where = "header at byte " + std::to_string(pos_);
    char h[kBlock];
    read_exact(h, kBlock, where);
    if (all_zero(h, kBlock)) {
      at_end_ = true;  // end-of-archive (the second zero block and any record padding follow)
      return false;
    }
    // Checksum: the unsigned sum with chksum counted as spaces (signed sums are accepted too).
    std::uint64_t stored = 0;
    if (!parse_octal(h + 148, 8, stored)) fail(where, "unreadable header checksum");
    long usum = 0, ssum = 0;
    for (std::size_t i = 0; i < kBlock; ++i) {
      const char c = (i >= 148 && i < 156) ? ' ' : h[i];
      usum += static_cast<unsigned char>(c);
      ssum += static_cast<signed char>(c);
    }
    if (static_cast<long>(stored) != usum && static_cast<long>(stored) != ssum)
      fail(where, "header checksum mismatch (corrupt or not a tar file)");

    std::string name = field_string(h, 100);
    if (std::memcmp(h + 257, "ustar", 5) == 0) {
      const std::string prefix = field_string(h + 345, 155);
      if (!prefix.empty()) name = prefix + "/" + name;
    }
    current_ = name;
    const std::string field = name.empty() ? where : name;
    std::uint64_t size = 0;
    if (static_cast<unsigned char>(h[124]) & 0x80) fail(field, "base-256 member sizes are not supported");
    if (!parse_octal(h + 124, 12, size)) fail(field, "unreadable member size");
    const char type = h[156];
    if (++members_ > opt_.max_members)
      fail(field, "more than " + std::to_string(opt_.max_members) + " members");
    if (type == 'x' || type == 'g' || type == 'L' || type == 'K')
      fail(field, std::string("extension record (typeflag '") + type + "') is not supported in shards");
    if (type == '1' || type == '2') fail(field, "links are not allowed in shards");
    if (type != '0' && type != '\0' && type != '5' && type != '7')
      fail(field, std::string("unsupported member type '") + type + "'");
    if (const std::string why = unsafe_name(name); !why.empty()) fail(field, why);
    if (size > opt_.max_member_bytes)
      fail(field, "member of " + std::to_string(size) + " bytes, above the limit of " +
                      std::to_string(opt_.max_member_bytes));
    const std::uint64_t pad = (kBlock - size % kBlock) % kBlock;
    if (pos_ + size > file_size_)
      fail(field, "truncated archive (member data runs past the end of the file)");
    if (type == '5') {  // directory: no data worth reading
      pending_ = size;
      pending_pad_ = pad;
      skip();
      continue;
    }
    if (!name.empty() && name.back() == '/') fail(field, "regular member with a directory name");
    member.name = std::move(name);
    member.size = size;
    member.data_offset = pos_;
    pending_ = size;
    pending_pad_ = pad;
    return true;
  }
}

void TarReader::read(std::string& out) {
  out.resize(static_cast<std::size_t>(pending_));
  read_exact(out.data(), out.size(), current_);
  pending_ = 0;
  skip_bytes(pending_pad_, current_);
  pending_pad_ = 0;
}

void TarReader::skip() {
  skip_bytes(pending_ + pending_pad_, current_);
  pending_ = 0;
  pending_pad_ = 0;
}

std::string TarReader::file_sha256() {
  // Consume the rest (end marker, record padding) through the hash.
  if (pending_ + pending_pad_ > 0) skip();
  const std::uint64_t rest = file_size_ >= pos_ ? file_size_ - pos_ : 0;
  if (opt_.hash) skip_bytes(rest, "end of archive");
  return sha_.hex_digest();
}

}  // namespace dmoe::shards
