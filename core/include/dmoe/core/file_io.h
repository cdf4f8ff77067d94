// Whole-file reads and crash-safe writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace dmoe {

// Opens a regular file read-only and returns its descriptor (the caller
// closes it) and size. Opened with O_NONBLOCK, which is cleared again after
// fstat: a FIFO without a writer would otherwise block open() forever; it is
// refused instead, like devices and folders. Error(kNoInput, path) "not a
// regular file" / "cannot open: ...".
int open_regular_file(const std::string& path, std::uint64_t* size = nullptr);

// Reads a whole file. Throws Error(kNoInput) when it is missing or unreadable.
// max_bytes bounds the size (Error(kDataErr) above it).
std::string read_file(const std::filesystem::path& path, std::uint64_t max_bytes = std::uint64_t{1} << 34);
// Same, into `out` (its capacity is reused: hot path for per-frame reads).
void read_file_into(const std::filesystem::path& path, std::string& out,
                    std::uint64_t max_bytes = std::uint64_t{1} << 34);

// Writes `data` to `path` atomically: a temp file beside it, fsync, rename, fsync
// of the directory. Nothing is ever half-written under the final name.
// Throws Error(kCantCreate / kIoErr).
void write_file_atomic(const std::filesystem::path& path, std::string_view data);

// kDeferred: the same temp-file + rename (never half-written under the final
// name, safe against a crashed process) but without the two fsyncs; the data
// is durable once the caller runs sync_filesystem(). For many small outputs
// (dmoe annotate writes ~7 files per clip; an fsync costs milliseconds).
enum class Durability { kFsync, kDeferred };
void write_file_atomic(const std::filesystem::path& path, std::string_view data, Durability durability);
// Like write_file_atomic, but leaves the file alone when it already holds
// exactly `data` (compared byte for byte; `scratch` is reused for the read).
// Returns whether it wrote. For reruns of deterministic batch jobs: replacing a
// file by rename makes ext4 (auto_da_alloc) flush the new data at once, which
// tripled the write stage of a `dmoe annotate --force` rerun.
bool write_file_if_changed(const std::filesystem::path& path, std::string_view data, Durability durability,
                           std::string& scratch);
// syncfs(2) of the file system holding `path` (a file or folder). Throws Error(kIoErr).
void sync_filesystem(const std::filesystem::path& path);

}  // namespace dmoe
