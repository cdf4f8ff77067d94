#include <gtest/gtest.h>

#include <filesystem>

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
