#include "dmoe/shards/tar_writer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "dmoe/core/big_buffer.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"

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
constexpr std::uint64_t kWritebackStep = std::uint64_t{8} << 20;  // start writeback every 8 MiB
// O_DIRECT wants buffer address, length and file offset aligned to the
// device's logical block (512 or 4096 bytes); 4096 covers both.
constexpr std::size_t kDirectAlign = 4096;
static_assert(TarWriter::kChunkBytes % kDirectAlign == 0);

// A chunk's buffer is 2 MiB aligned (BigBuffer): enough for O_DIRECT, and
// on huge pages under the dmoe binary's allocator.
struct Chunk {
  BigBuffer data{TarWriter::kChunkBytes};
  std::size_t size = 0;
};

// Chunks outlive their writer: the next shard takes them already faulted in
// (a fresh 4 MiB buffer costs the kernel a huge-page clear, and on a VM the
// host's backing of new memory).
class ChunkPool {
 public:
  static ChunkPool& instance() {
    static ChunkPool pool;
    return pool;
  }
  std::unique_ptr<Chunk> take() {
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (!free_.empty()) {
        std::unique_ptr<Chunk> c = std::move(free_.back());
        free_.pop_back();
        return c;
      }
    }
    return std::make_unique<Chunk>();
  }
  void give(std::unique_ptr<Chunk> c) {
    c->size = 0;
    std::lock_guard<std::mutex> lock(mu_);
    if (free_.size() < kKeep) free_.push_back(std::move(c));
  }

 private:
  static constexpr std::size_t kKeep = 32;  // 128 MiB
  std::mutex mu_;
  std::vector<std::unique_ptr<Chunk>> free_;
};

}  // namespace

// The caller fills chunks; a hasher thread hashes them in order (SHA-256) and
// a writer thread writes them, then fsyncs and closes the file. A chunk goes
// current (the caller's) -> to_hash -> to_write -> spare -> current.
struct TarWriter::Pipeline {
  std::string path;
  int fd = -1;
  bool durable = true;
  bool direct = false;  // fd has O_DIRECT: chunks go from our buffers to the disk
  // One lock; a condition variable per waiting party, each told only what it
  // waits for (a wake-up costs a lot on a VM).
  std::mutex mu;
  std::condition_variable caller_cv, hasher_cv, writer_cv;
  std::deque<std::unique_ptr<Chunk>> to_hash, to_write, spare;
  std::unique_ptr<Chunk> current;  // the caller's
  std::size_t chunks = 0;          // taken from the pool so far (at most kQueuedChunks + 2)
  bool closing = false, hashed_all = false, abort = false;
  std::exception_ptr error;
  Sha256 sha;
  std::uint64_t on_disk = 0, synced = 0;  // bytes handed to the kernel / whose write-back was started
  std::thread hasher, writer;

  ~Pipeline() {
    ChunkPool& pool = ChunkPool::instance();
    if (current) pool.give(std::move(current));
    for (auto* q : {&to_hash, &to_write, &spare})
      for (auto& c : *q) pool.give(std::move(c));
  }

  void notify_all() {
    caller_cv.notify_all();
    hasher_cv.notify_all();
    writer_cv.notify_all();
  }

  void fail(std::exception_ptr e) {
    std::lock_guard<std::mutex> lock(mu);
    if (!error) error = e;
    abort = true;
    notify_all();
  }

  // ------------------------------------------------------------ caller side

  // Hands the current chunk on and takes an empty one (waits while
  // kQueuedChunks are on their way).
  void rotate() {
    std::unique_lock<std::mutex> lock(mu);
    if (current && current->size > 0) {
      to_hash.push_back(std::move(current));
      hasher_cv.notify_one();
    }
    if (current) return;
    caller_cv.wait(lock, [&] {
      return abort || !spare.empty() ||
             (chunks < kQueuedChunks + 2 && to_hash.size() + to_write.size() < kQueuedChunks);
    });
    if (abort) return;
    if (!spare.empty()) {
      current = std::move(spare.front());
      spare.pop_front();
    } else {
      ++chunks;
      lock.unlock();
      current = ChunkPool::instance().take();
    }
  }

  // ------------------------------------------------------------ the two stages

  // One stage: takes the chunks of `in` in order until `done` (set by the
  // stage before) and `in` is empty, runs `work` on each and hands it to `out`
  // (waking `out_cv`). Returns false when the pipeline was aborted (an error
  // here or elsewhere).
  template <class Work>
  bool run_stage(std::condition_variable& in_cv, std::deque<std::unique_ptr<Chunk>>& in, const bool& done,
                 Work work, std::deque<std::unique_ptr<Chunk>>& out, std::condition_variable& out_cv) {
    for (;;) {
      std::unique_ptr<Chunk> c;
      {
        std::unique_lock<std::mutex> lock(mu);
        in_cv.wait(lock, [&] { return abort || !in.empty() || done; });
        if (abort) return false;
        if (in.empty()) return true;  // done
        c = std::move(in.front());
        in.pop_front();
      }
      try {
        work(*c);
      } catch (...) {
        fail(std::current_exception());
        return false;
      }
      std::lock_guard<std::mutex> lock(mu);
      out.push_back(std::move(c));
      out_cv.notify_one();
    }
  }

  void run_hasher() {
    if (!run_stage(
            hasher_cv, to_hash, closing, [&](Chunk& c) { sha.update(c.data.data(), c.size); }, to_write,
            writer_cv))
      return;
    std::lock_guard<std::mutex> lock(mu);
    hashed_all = true;
    writer_cv.notify_one();
  }

  // Leaves O_DIRECT for the rest of the file (its unaligned tail, or a file
  // system that refuses direct I/O at write time).
  void leave_direct() {
    direct = false;
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags < 0 || ::fcntl(fd, F_SETFL, flags & ~O_DIRECT) != 0)
      throw Error(ExitCode::kIoErr, path, "", std::string("fcntl failed: ") + std::strerror(errno));
  }

  void write_fd(const char* data, std::size_t size) {
    std::size_t put = 0;
    while (put < size) {
      std::size_t want = size - put;
      if (direct) {
        const bool aligned = reinterpret_cast<std::uintptr_t>(data + put) % kDirectAlign == 0 &&
                             (on_disk + put) % kDirectAlign == 0 && want >= kDirectAlign;
        if (aligned)
          want -= want % kDirectAlign;  // the unaligned tail (end of the file) follows buffered
        else
          leave_direct();
      }
      const ssize_t n = ::write(fd, data + put, want);
      if (n < 0) {
        if (errno == EINTR) continue;
        if (errno == EINVAL && direct) {  // direct I/O refused here: buffered from now on
          leave_direct();
          continue;
        }
        throw Error(ExitCode::kIoErr, path, "", std::string("write failed: ") + std::strerror(errno));
      }
      put += static_cast<std::size_t>(n);
    }
    on_disk += size;
    // Buffered (no direct I/O here) and durable: start the write-back of what
    // is written so far, so that the final fsync has little left to wait for.
    if (durable && !direct && on_disk - synced >= kWritebackStep) {
      ::sync_file_range(fd, static_cast<off_t>(synced), static_cast<off_t>(on_disk - synced),
                        SYNC_FILE_RANGE_WRITE);
      synced = on_disk;
    }
  }

  void run_writer() {
    const auto write = [&](Chunk& c) {
      write_fd(c.data.data(), c.size);
      c.size = 0;
    };
    if (!run_stage(writer_cv, to_write, hashed_all, write, spare, caller_cv)) return;
    // Drained: make the file durable and close it, still off the caller's thread.
    std::string failed;
    if (durable && ::fsync(fd) != 0) failed = std::string("fsync failed: ") + std::strerror(errno);
    const int f = fd;
    fd = -1;
    if (::close(f) != 0 && failed.empty()) failed = std::string("close failed: ") + std::strerror(errno);
    if (!failed.empty()) fail(std::make_exception_ptr(Error(ExitCode::kIoErr, path, "", failed)));
  }

  void join() {
    if (hasher.joinable()) hasher.join();
    if (writer.joinable()) writer.join();
  }

  // Stops the stages without finishing the archive (an error on the caller's side).
  void abort_and_join() {
    {
      std::lock_guard<std::mutex> lock(mu);
      abort = true;
      notify_all();
    }
    join();
  }
};

TarWriter::TarWriter(const std::filesystem::path& path, bool fsync, bool direct_io)
    : path_(path.string()), pipe_(std::make_unique<Pipeline>()) {
  pipe_->path = path_;
  pipe_->durable = fsync;
  constexpr int kFlags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
  // Shards are written with O_DIRECT: the chunks go to the disk from our
  // (reused) buffers instead of being copied into hundreds of MB of fresh
  // page cache, which an fsync then waits to write back, and which would
  // push the dataset's images out of the cache. File systems without direct
  // I/O get the buffered path.
  if (direct_io) {
    pipe_->fd = ::open(path_.c_str(), kFlags | O_DIRECT, 0644);
    pipe_->direct = pipe_->fd >= 0;
  }
  if (pipe_->fd < 0) pipe_->fd = ::open(path_.c_str(), kFlags, 0644);
  if (pipe_->fd < 0)
    throw Error(ExitCode::kCantCreate, path_, "", std::string("cannot create: ") + std::strerror(errno));
  pipe_->hasher = std::thread([p = pipe_.get()] { p->run_hasher(); });
  pipe_->writer = std::thread([p = pipe_.get()] { p->run_writer(); });
}

TarWriter::TarWriter(std::string* memory) : path_("<memory>"), memory_(memory) {}

TarWriter::~TarWriter() {
  if (!pipe_) return;
  pipe_->abort_and_join();
  if (pipe_->fd >= 0) ::close(pipe_->fd);
}

void TarWriter::check_writer() const {
  if (!pipe_) return;
  std::lock_guard<std::mutex> lock(pipe_->mu);
  if (pipe_->error) std::rethrow_exception(pipe_->error);
}

char* TarWriter::room(std::size_t& n) {
  Pipeline& p = *pipe_;
  if (!p.current || p.current->size == kChunkBytes) {
    p.rotate();
    if (!p.current) {  // a stage stopped: its error
      check_writer();
      throw Error(ExitCode::kSoftware, path_, "", "the tar writer thread has stopped");
    }
  }
  n = std::min(n, kChunkBytes - p.current->size);
  return p.current->data.data() + p.current->size;
}

void TarWriter::commit(std::size_t n) {
  pipe_->current->size += n;
  written_ += n;
}

void TarWriter::put(const char* data, std::size_t n) {
  if (memory_) {
    sha_.update(data, n);
    written_ += n;
    memory_->append(data, n);
    return;
  }
  while (n > 0) {
    std::size_t k = n;
    char* dst = room(k);
    std::memcpy(dst, data, k);
    commit(k);
    data += k;
    n -= k;
  }
}

void TarWriter::header(std::string_view name, std::uint64_t size) {
  if (finished_) throw Error(ExitCode::kSoftware, path_, std::string(name), "add after finish");
  check_writer();
  char h[tar::kBlock];
  try {
    tar::encode_header(name, size, h);
  } catch (const Error& e) {
    throw Error(e.code(), path_, e.field(), e.message());
  }
  put(h, tar::kBlock);
}

void TarWriter::pad(std::uint64_t size) {
  static const char kZeros[tar::kBlock] = {};
  if (const std::size_t rem = size % tar::kBlock; rem != 0) put(kZeros, tar::kBlock - rem);
}

void TarWriter::add(std::string_view name, std::string_view data) {
  header(name, data.size());
  put(data.data(), data.size());
  pad(data.size());
}

void TarWriter::add_file(std::string_view name, const std::filesystem::path& file, std::uint64_t max_bytes) {
  if (memory_) {
    std::string data;
    read_file_into(file, data, max_bytes);
    add(name, data);
    return;
  }
  std::uint64_t size = 0;
  const int fd = open_regular_file(file.string(), &size);
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  if (size > max_bytes)
    throw_data_error(file.string(), "", "file above " + std::to_string(max_bytes >> 20) + " MiB");
  header(name, size);
  std::uint64_t left = size;
  while (left > 0) {
    std::size_t k = static_cast<std::size_t>(std::min<std::uint64_t>(left, kChunkBytes));
    char* dst = room(k);
    const ssize_t n = ::read(fd, dst, k);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0)
      throw Error(ExitCode::kIoErr, file.string(), "",
                  n < 0 ? std::string("read failed: ") + std::strerror(errno)
                        : std::string("file shrank while reading"));
    commit(static_cast<std::size_t>(n));
    left -= static_cast<std::uint64_t>(n);
  }
  pad(size);
}

void TarWriter::finish_async() {
  if (finished_) return;
  static const char kZeros[2 * tar::kBlock] = {};
  check_writer();
  put(kZeros, sizeof kZeros);
  finished_ = true;
  if (memory_) {
    sha_hex_ = sha_.hex_digest();
    return;
  }
  std::lock_guard<std::mutex> lock(pipe_->mu);
  if (pipe_->current && pipe_->current->size > 0) pipe_->to_hash.push_back(std::move(pipe_->current));
  pipe_->closing = true;
  pipe_->hasher_cv.notify_one();
}

void TarWriter::wait() {
  if (!finished_) throw Error(ExitCode::kSoftware, path_, "", "wait before finish_async");
  if (!pipe_ || !pipe_->writer.joinable()) return;
  pipe_->join();
  check_writer();
  sha_hex_ = pipe_->sha.hex_digest();
}

void TarWriter::finish() {
  finish_async();
  wait();
}

}  // namespace dmoe::shards
