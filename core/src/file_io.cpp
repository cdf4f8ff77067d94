#include "dmoe/core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <random>

#include "dmoe/core/error.h"

namespace dmoe {

int open_regular_file(const std::string& path, std::uint64_t* size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw_no_input(path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw_no_input(path, "not a regular file");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  if (size != nullptr) *size = static_cast<std::uint64_t>(st.st_size);
  return fd;
}

std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes) {
  std::string out;
  read_file_into(path, out, max_bytes);
  return out;
}

void read_file_into(const std::filesystem::path& path, std::string& out, std::uint64_t max_bytes) {
  out.clear();
  const std::string& name = path.native();
  std::uint64_t file_size = 0;
  const int fd = open_regular_file(name, &file_size);
  if (file_size > max_bytes) {
    ::close(fd);
    throw_data_error(
        name, "",
        "file is " + std::to_string(file_size) + " bytes, above the limit of " + std::to_string(max_bytes));
  }
  out.resize(static_cast<std::size_t>(file_size));
  std::size_t got = 0;
  while (got < out.size()) {
    ssize_t n = ::read(fd, out.data() + got, out.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      throw Error(ExitCode::kIoErr, name, "", std::string("read failed: ") + std::strerror(e));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  out.resize(got);
  ::close(fd);
}

void write_file_atomic(const std::filesystem::path& path, std::string_view data) {
  write_file_atomic(path, data, Durability::kFsync);
}

bool write_file_if_changed(const std::filesystem::path& path, std::string_view data, Durability durability,
                           std::string& scratch) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);  // a FIFO there: not "same"
  if (fd >= 0) {
    struct stat st {};
    bool same =
        ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) == data.size();
    if (same) {
      scratch.resize(data.size());
      std::size_t got = 0;
      while (got < data.size()) {
        const ssize_t n = ::read(fd, scratch.data() + got, data.size() - got);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        got += static_cast<std::size_t>(n);
      }
      same = got == data.size() && std::string_view(scratch.data(), got) == data;
    }
    ::close(fd);
    if (same) return false;
  }
  write_file_atomic(path, data, durability);
  return true;
}

void sync_filesystem(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0)
    throw Error(ExitCode::kIoErr, path.string(), "", std::string("cannot open: ") + std::strerror(errno));
  const int rc = ::syncfs(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0)
    throw Error(ExitCode::kIoErr, path.string(), "", std::string("syncfs failed: ") + std::strerror(e));
}

void write_file_atomic(const std::filesystem::path& path, std::string_view data, Durability durability) {
  const bool sync = durability == Durability::kFsync;
  const std::string name = path.string();
  std::filesystem::path dir = path.parent_path();
  if (dir.empty()) dir = ".";
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error(ExitCode::kCantCreate, dir.string(), "", "cannot create directory: " + ec.message());

  std::random_device rd;
  std::string tmp = name + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(rd());
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0)
    throw Error(ExitCode::kCantCreate, name, "", std::string("cannot create: ") + std::strerror(errno));
  std::size_t put = 0;
  while (put < data.size()) {
    ssize_t n = ::write(fd, data.data() + put, data.size() - put);
    if (n < 0) {
      if (errno == EINTR) continue;
      int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw Error(ExitCode::kIoErr, name, "", std::string("write failed: ") + std::strerror(e));
    }
    put += static_cast<std::size_t>(n);
  }
  if ((sync && ::fsync(fd) != 0) || ::close(fd) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw Error(ExitCode::kIoErr, name, "", std::string("fsync/close failed: ") + std::strerror(e));
  }
  if (::rename(tmp.c_str(), name.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp.c_str());
    throw Error(ExitCode::kIoErr, name, "", std::string("rename failed: ") + std::strerror(e));
  }
  if (!sync) return;
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace dmoe
