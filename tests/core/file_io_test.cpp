#include "dmoe/core/file_io.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/sha256.h"
#include "test_support.h"

namespace dmoe {
namespace {
namespace fs = std::filesystem;

std::size_t count_entries(const fs::path& dir) {
  std::size_t n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

TEST(ErrorTest, WhatNamesFileAndField) {
  const Error e(ExitCode::kDataErr, "a/b.json", "bounding_boxes[3].extent", "expected an array");
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_EQ(static_cast<int>(e.code()), 65);
  EXPECT_EQ(e.file(), "a/b.json");
  EXPECT_EQ(e.field(), "bounding_boxes[3].extent");
  EXPECT_EQ(e.message(), "expected an array");
  EXPECT_STREQ(e.what(), "a/b.json: bounding_boxes[3].extent: expected an array");
  EXPECT_STREQ(Error(ExitCode::kUsage, "", "", "bad flag").what(), "bad flag");
  EXPECT_STREQ(Error(ExitCode::kUsage, "f", "", "m").what(), "f: m");
}

TEST(ErrorTest, Shorthands) {
  try {
    throw_data_error("f.json", "x", "bad");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
    EXPECT_STREQ(e.what(), "f.json: x: bad");
  }
  try {
    throw_no_input("missing.json", "cannot open");
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_EQ(static_cast<int>(e.code()), 66);
    EXPECT_EQ(e.field(), "");
  }
}

TEST(FileIoTest, AtomicWriteRoundTripLeavesNoTempFiles) {
  test::TempDir dir;
  const fs::path p = dir / "sub" / "out.json";
  write_file_atomic(p, "first");
  EXPECT_EQ(read_file(p), "first");
  write_file_atomic(p, std::string(100000, 'z'));  // replace
  EXPECT_EQ(read_file(p), std::string(100000, 'z'));
  write_file_atomic(p, "");
  EXPECT_EQ(read_file(p), "");
  EXPECT_EQ(count_entries(dir / "sub"), 1u);  // no *.tmp.* left behind
  EXPECT_EQ(fs::directory_iterator(dir / "sub")->path().filename(), "out.json");
}

TEST(FileIoTest, AtomicWriteFailureLeavesNoTempFiles) {
  test::TempDir dir;
  fs::create_directories(dir / "target_is_dir");
  fs::create_directories(dir / "target_is_dir" / "child");  // rename onto a non-empty dir fails
  EXPECT_THROW(write_file_atomic(dir / "target_is_dir", "x"), Error);
  EXPECT_EQ(count_entries(dir.path()), 1u);
}

TEST(FileIoTest, MissingFileIsNoInput) {
  test::TempDir dir;
  try {
    read_file(dir / "nope.json");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
    EXPECT_EQ(e.file(), (dir / "nope.json").string());
    EXPECT_NE(std::string(e.what()).find("nope.json"), std::string::npos);
  }
  try {
    read_file(dir.path());  // a directory
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
  }
}

// Issue 15 #1: a FIFO without a writer used to block open() forever. Refused at
// once now (no writer is ever opened here: a hang is the failure).
TEST(FileIoTest, FifoIsRefusedAtOnce) {
  test::TempDir dir;
  const fs::path fifo = dir / "f.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (const auto& read : std::vector<std::function<void()>>{
           [&] { read_file(fifo); }, [&] { sha256_file(fifo); }, [&] { open_regular_file(fifo.string()); }}) {
    try {
      read();
      FAIL() << "no error";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kNoInput);
      EXPECT_EQ(e.file(), fifo.string());
      EXPECT_NE(std::string(e.what()).find("not a regular file"), std::string::npos) << e.what();
    }
  }
  // An output path that is a FIFO is replaced (never opened for a blocking read).
  std::string scratch;
  EXPECT_TRUE(write_file_if_changed(fifo, "x", Durability::kDeferred, scratch));
  EXPECT_EQ(read_file(fifo), "x");
}

TEST(FileIoTest, SizeBoundAndReadInto) {
  test::TempDir dir;
  write_file_atomic(dir / "f", "0123456789");
  EXPECT_EQ(read_file(dir / "f", 10), "0123456789");
  try {
    read_file(dir / "f", 9);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr);
  }
  std::string buf(1000, 'q');
  read_file_into(dir / "f", buf);
  EXPECT_EQ(buf, "0123456789");
  EXPECT_GE(buf.capacity(), 1000u);  // capacity kept for the next read
}

}  // namespace
}  // namespace dmoe
