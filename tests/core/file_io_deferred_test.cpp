#include <gtest/gtest.h>

#include <sys/stat.h>

#include <filesystem>
#include <string>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "test_support.h"

namespace {

TEST(FileIoDeferred, WritesAtomicallyWithoutFsyncAndSyncsLater) {
  dmoe::test::TempDir d;
  const auto p = d / "sub/out.json";
  dmoe::write_file_atomic(p, "first", dmoe::Durability::kDeferred);
  EXPECT_EQ(dmoe::read_file(p), "first");
  dmoe::write_file_atomic(p, "second, longer", dmoe::Durability::kDeferred);
  EXPECT_EQ(dmoe::read_file(p), "second, longer");
  dmoe::write_file_atomic(p, "third", dmoe::Durability::kFsync);
  EXPECT_EQ(dmoe::read_file(p), "third");
  dmoe::sync_filesystem(d.path());
  // No temp files left behind.
  int n = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(d.path()))
    n += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(n, 1);
  EXPECT_THROW(dmoe::sync_filesystem(d / "missing"), dmoe::Error);
}

}  // namespace

namespace {

TEST(FileIoIfChanged, KeepsAnIdenticalFileAndReplacesADifferentOne) {
  dmoe::test::TempDir d;
  const auto p = d / "labels/a.json";
  std::string scratch;
  EXPECT_TRUE(dmoe::write_file_if_changed(p, "{\"0\": \"NULL\"}", dmoe::Durability::kDeferred, scratch));
  const auto ino = [&] {
    struct stat st {};
    EXPECT_EQ(::stat(p.c_str(), &st), 0);
    return st.st_ino;
  };
  const auto first = ino();
  // Same bytes: not rewritten (the inode stays; a rename would give a new one).
  EXPECT_FALSE(dmoe::write_file_if_changed(p, "{\"0\": \"NULL\"}", dmoe::Durability::kDeferred, scratch));
  EXPECT_EQ(ino(), first);
  // Same size, other bytes; then another size: rewritten each time.
  EXPECT_TRUE(dmoe::write_file_if_changed(p, "{\"0\": \"BACK\"}", dmoe::Durability::kDeferred, scratch));
  EXPECT_EQ(dmoe::read_file(p), "{\"0\": \"BACK\"}");
  EXPECT_TRUE(dmoe::write_file_if_changed(p, "{}", dmoe::Durability::kFsync, scratch));
  EXPECT_EQ(dmoe::read_file(p), "{}");
  EXPECT_TRUE(dmoe::write_file_if_changed(p, "", dmoe::Durability::kDeferred, scratch));
  EXPECT_EQ(dmoe::read_file(p), "");
  EXPECT_FALSE(dmoe::write_file_if_changed(p, "", dmoe::Durability::kDeferred, scratch));
}

}  // namespace
