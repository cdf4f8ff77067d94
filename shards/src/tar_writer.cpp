#include "dmoe/shards/tar_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "dmoe/core/error.h"

namespace dmoe::shards {
namespace tar {

std::string member_name_problem(std::string_view name) {
  if (name.empty()) return "empty member name";
  if (name.size() > kMaxName)
    return "member name is " + std::to_string(name.size()) + " bytes, above the ustar limit of 100";
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == '/';
    if (!ok) return "member name has a character outside [A-Za-z0-9_./-]";
  }
  if (name.front() == '/') return "absolute member name";
  std::size_t start = 0;
  while (start <= name.size()) {
    std::size_t end = name.find('/', start);
    if (end == std::string_view::npos) end = name.size();
    const std::string_view part = name.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return "member name has an empty, '.' or '..' component";
    start = end + 1;
  }
  return {};
}

namespace {
// Writes `v` as zero-padded octal in `width - 1` digits plus a NUL.
void octal(char* field, std::size_t width, std::uint64_t v) {
  for (std::size_t i = width - 1; i-- > 0;) {
    field[i] = static_cast<char>('0' + (v & 7));
    v >>= 3;
  }
  field[width - 1] = '\0';
}
}  // namespace

void encode_header(std::string_view name, std::uint64_t size, char out[kBlock]) {
  if (const std::string why = member_name_problem(name); !why.empty())
    throw Error(ExitCode::kSoftware, "", std::string(name), why);
  if (size > kMaxMemberBytes) throw Error(ExitCode::kSoftware, "", std::string(name), "member above 8 GiB");
  std::memset(out, 0, kBlock);
  std::memcpy(out, name.data(), name.size());  // name[100]
  octal(out + 100, 8, 0444);                   // mode (ecosystem.md §1.6 item 8)
  octal(out + 108, 8, 0);                      // uid
  octal(out + 116, 8, 0);                      // gid
  octal(out + 124, 12, size);                  // size
  octal(out + 136, 12, 0);                     // mtime: fixed, for reproducible shards
  std::memset(out + 148, ' ', 8);              // chksum, counted as spaces
  out[156] = '0';                              // typeflag: regular file
  std::memcpy(out + 257, "ustar", 6);          // magic "ustar\0"
  std::memcpy(out + 263, "00", 2);             // version
  std::memcpy(out + 265, "dmoe", 4);           // uname[32]
  std::memcpy(out + 297, "dmoe", 4);           // gname[32]
  octal(out + 329, 8, 0);                      // devmajor
  octal(out + 337, 8, 0);                      // devminor
  unsigned sum = 0;
  for (std::size_t i = 0; i < kBlock; ++i) sum += static_cast<unsigned char>(out[i]);
  // chksum: six octal digits, NUL, space (the POSIX/GNU layout).
  std::snprintf(out + 148, 8, "%06o", sum & 0777777u);
  out[155] = ' ';
}

}  // namespace tar

namespace {
constexpr std::size_t kBufferBytes = std::size_t{4} << 20;
constexpr std::size_t kDirectBytes = std::size_t{64} << 10;   // larger members skip the buffer
constexpr std::uint64_t kWritebackStep = std::uint64_t{8} << 20;  // start writeback every 8 MiB
}

TarWriter::TarWriter(const std::filesystem::path& path) : path_(path.string()) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw Error(ExitCode::kCantCreate, path_, "", std::string("cannot create: ") + std::strerror(errno));
  buf_.reserve(kBufferBytes);
}

TarWriter::TarWriter(std::string* memory) : path_("<memory>"), memory_(memory) {}

TarWriter::~TarWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void TarWriter::write_fd(const char* data, std::size_t size) {
  std::size_t put = 0;
  while (put < size) {
    const ssize_t n = ::write(fd_, data + put, size - put);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error(ExitCode::kIoErr, path_, "", std::string("write failed: ") + std::strerror(errno));
    }
    put += static_cast<std::size_t>(n);
  }
  on_disk_ += size;
  // Start the write-back of what is written so far, so that the final fsync
  // has little left to wait for (disk I/O overlaps the rest of the build).
  if (on_disk_ - synced_ >= kWritebackStep) {
    ::sync_file_range(fd_, static_cast<off_t>(synced_), static_cast<off_t>(on_disk_ - synced_), SYNC_FILE_RANGE_WRITE);
    synced_ = on_disk_;
  }
}

void TarWriter::flush() {
  if (memory_) return;
  write_fd(buf_.data(), buf_.size());
  buf_.clear();
}

void TarWriter::put(const char* data, std::size_t n) {
  sha_.update(data, n);
  written_ += n;
  if (memory_) {
    memory_->append(data, n);
    return;
  }
  if (n >= kDirectBytes) {  // large member: written straight from the caller's memory
    flush();
    write_fd(data, n);
    return;
  }
  if (buf_.size() + n > kBufferBytes) flush();
  buf_.append(data, n);
}

void TarWriter::add(std::string_view name, std::string_view data) {
  if (finished_) throw Error(ExitCode::kSoftware, path_, std::string(name), "add after finish");
  char header[tar::kBlock];
  try {
    tar::encode_header(name, data.size(), header);
  } catch (const Error& e) {
    throw Error(e.code(), path_, e.field(), e.message());
  }
  put(header, tar::kBlock);
  put(data.data(), data.size());
  static const char kZeros[tar::kBlock] = {};
  if (const std::size_t rem = data.size() % tar::kBlock; rem != 0) put(kZeros, tar::kBlock - rem);
}

void TarWriter::finish() {
  if (finished_) return;
  static const char kZeros[2 * tar::kBlock] = {};
  put(kZeros, sizeof kZeros);
  sha_hex_ = sha_.hex_digest();
  finished_ = true;
  if (memory_) return;
  flush();
  if (::fsync(fd_) != 0) throw Error(ExitCode::kIoErr, path_, "", std::string("fsync failed: ") + std::strerror(errno));
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) throw Error(ExitCode::kIoErr, path_, "", std::string("close failed: ") + std::strerror(errno));
}

}  // namespace dmoe::shards
