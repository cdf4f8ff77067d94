// The ustar writer (deterministic headers, name rules) and the safe reader
// (absolute paths, '..', links, checksums, bounded sizes, truncation).
#include <gtest/gtest.h>

#include <fstream>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/sha256.h"
#include "dmoe/shards/sample.h"
#include "dmoe/shards/tar_reader.h"
#include "dmoe/shards/tar_writer.h"
#include "test_support.h"

namespace dmoe::shards {
namespace {
namespace fs = std::filesystem;

std::string write_mem(const std::vector<std::pair<std::string, std::string>>& members) {
  std::string mem;
  TarWriter w(&mem);
  for (const auto& [n, d] : members) w.add(n, d);
  w.finish();
  return mem;
}

ExitCode code_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.code();
  }
  return ExitCode::kOk;
}

TEST(TarWriter, DeterministicUstarHeaders) {
  const std::string t =
      write_mem({{"a/00001.meta.json", "{}"}, {"a/00001.state.npy", std::string(513, 'x')}});
  // header + 1 block, header + 2 blocks, 2 zero blocks
  ASSERT_EQ(t.size(), 512u * (2 + 3 + 2));
  EXPECT_EQ(t.substr(0, 17), "a/00001.meta.json");
  EXPECT_EQ(t.substr(100, 8), std::string("0000444\0", 8));        // mode
  EXPECT_EQ(t.substr(124, 12), std::string("00000000002\0", 12));  // size
  EXPECT_EQ(t.substr(136, 12), std::string("00000000000\0", 12));  // mtime 0
  EXPECT_EQ(t[156], '0');
  EXPECT_EQ(t.substr(257, 8), std::string("ustar\0"
                                          "00",
                                          8));
  EXPECT_EQ(t.substr(265, 4), "dmoe");
  EXPECT_EQ(t.substr(t.size() - 1024), std::string(1024, '\0'));
  EXPECT_EQ(write_mem({{"a/00001.meta.json", "{}"}, {"a/00001.state.npy", std::string(513, 'x')}}), t);
}

TEST(TarWriter, RejectsBadNames) {
  std::string mem;
  TarWriter w(&mem);
  EXPECT_EQ(code_of([&] { w.add("/etc/passwd", "x"); }), ExitCode::kSoftware);
  EXPECT_EQ(code_of([&] { w.add("a/../b.txt", "x"); }), ExitCode::kSoftware);
  EXPECT_EQ(code_of([&] { w.add("a b.txt", "x"); }), ExitCode::kSoftware);
  EXPECT_EQ(code_of([&] { w.add(std::string(101, 'a'), "x"); }), ExitCode::kSoftware);
  EXPECT_EQ(code_of([&] { w.add(std::string(100, 'a'), "x"); }), ExitCode::kOk);
  EXPECT_FALSE(tar::member_name_problem("./x.jpg").empty());
}

TEST(TarWriter, FilesAndPipelinedChunksGiveTheSameArchiveAsMemory) {
  // Members that span chunk boundaries, files read straight into the chunks,
  // finish_async + wait: the file equals the in-memory archive, and its
  // sha256() is the hash of the file's bytes.
  test::TempDir dir;
  std::string big(TarWriter::kChunkBytes + 12345, 'x');
  for (std::size_t i = 0; i < big.size(); i += 4099) big[i] = static_cast<char>('a' + i % 26);
  write_file_atomic(dir / "img.jpg", big);
  write_file_atomic(dir / "small.bin", "tiny");
  std::string mem;
  {
    TarWriter m(&mem);
    for (int k = 0; k < 3; ++k) {
      m.add("k" + std::to_string(k) + ".json", std::string(700 * k + 1, 'j'));
      m.add_file("k" + std::to_string(k) + ".jpg", dir / "img.jpg");
      m.add_file("k" + std::to_string(k) + ".bin", dir / "small.bin");
    }
    m.finish();
  }
  TarWriter f(dir / "out.tar");
  for (int k = 0; k < 3; ++k) {
    f.add("k" + std::to_string(k) + ".json", std::string(700 * k + 1, 'j'));
    f.add_file("k" + std::to_string(k) + ".jpg", dir / "img.jpg");
    f.add_file("k" + std::to_string(k) + ".bin", dir / "small.bin");
  }
  f.finish_async();
  f.wait();
  const std::string bytes = read_file(dir / "out.tar");
  EXPECT_EQ(bytes, mem);
  EXPECT_EQ(f.bytes_written(), bytes.size());
  EXPECT_EQ(f.sha256(), sha256_hex(bytes));
  EXPECT_GT(bytes.size(), 3 * TarWriter::kChunkBytes);
}

TEST(TarWriter, DirectIoTailsAndNoFsyncGiveTheSameBytes) {
  // Shard files are written with O_DIRECT in 4096-byte units; the end of the
  // file (not a multiple of 4096, or exactly one) follows buffered. With and
  // without fsync, with and without direct I/O, the file equals the
  // in-memory archive.
  test::TempDir dir;
  for (const std::size_t size : {std::size_t{2560}, std::size_t{2561}, TarWriter::kChunkBytes - 1536,
                                 2 * TarWriter::kChunkBytes + 7}) {
    for (const int mode : {0, 1, 2, 3}) {
      const bool fsync = mode & 1, direct = mode & 2;
      std::string data(size, 'd');
      for (std::size_t i = 0; i < data.size(); i += 97) data[i] = static_cast<char>('a' + i % 23);
      std::string mem;
      {
        TarWriter m(&mem);
        m.add("x.bin", data);
        m.finish();
      }
      const fs::path out = dir / ("d" + std::to_string(size) + "m" + std::to_string(mode) + ".tar");
      TarWriter f(out, fsync, direct);
      f.add("x.bin", data);
      f.finish();
      const std::string bytes = read_file(out);
      EXPECT_EQ(bytes.size(), mem.size()) << size;
      EXPECT_TRUE(bytes == mem) << size << " mode " << mode;
      EXPECT_EQ(f.sha256(), sha256_hex(bytes));
    }
  }
  // 512 + 2560 + 1024: the whole file is one 4096-byte block.
  EXPECT_EQ(fs::file_size(dir / "d2560m3.tar"), 4096u);
}

TEST(TarWriter, AWriteErrorOfTheWriterThreadIsRethrown) {
  // /dev/full: every write fails with ENOSPC in the writer thread; the error
  // reaches the caller (kIoErr, naming the file) by a later add or finish.
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  TarWriter w("/dev/full");
  const std::string big(TarWriter::kChunkBytes, 'z');
  const auto code = code_of([&] {
    for (int i = 0; i < 16; ++i) {
      std::string name = std::to_string(i);
      name += ".bin";
      w.add(name, big);
    }
    w.finish();
  });
  EXPECT_EQ(code, ExitCode::kIoErr);
  try {
    w.finish();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

TEST(TarWriter, AddFileErrorsNameTheFile) {
  test::TempDir dir;
  fs::create_directories(dir / "adir");
  write_file_atomic(dir / "big.jpg", std::string(3000, 'b'));
  TarWriter w(dir / "out.tar");
  EXPECT_EQ(code_of([&] { w.add_file("a.jpg", dir / "missing.jpg"); }), ExitCode::kNoInput);
  EXPECT_EQ(code_of([&] { w.add_file("a.jpg", dir / "adir"); }), ExitCode::kNoInput);
  EXPECT_EQ(code_of([&] { w.add_file("a.jpg", dir / "big.jpg", 2000); }), ExitCode::kDataErr);
  try {
    w.add_file("a.jpg", dir / "missing.jpg");
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.jpg"), std::string::npos) << e.what();
  }
  // The writer is still usable after refused members; nothing of them was written.
  w.add_file("a.jpg", dir / "big.jpg");
  w.finish();
  TarReader r(dir / "out.tar");
  TarMember m;
  ASSERT_TRUE(r.next(m));
  EXPECT_EQ(m.name, "a.jpg");
  std::string data;
  r.read(data);
  EXPECT_EQ(data, std::string(3000, 'b'));
  EXPECT_FALSE(r.next(m));
}

TEST(TarWriter, ADestroyedUnfinishedWriterStopsCleanly) {
  test::TempDir dir;
  {
    TarWriter w(dir / "partial.tar");
    w.add("a.txt", std::string(TarWriter::kChunkBytes * 3, 'a'));  // several chunks in flight
  }  // no finish(): the writer thread is stopped, the file is closed
  EXPECT_TRUE(fs::exists(dir / "partial.tar"));
  {
    TarWriter w(dir / "async.tar");
    w.add("a.txt", "x");
    w.finish_async();
  }  // finish_async() without wait()
  EXPECT_TRUE(fs::exists(dir / "async.tar"));
}

TEST(TarReader, ReadsWhatTheWriterWrote) {
  test::TempDir dir;
  std::string big(300000, '\0');
  for (std::size_t i = 0; i < big.size(); ++i) big[i] = static_cast<char>(i * 7);
  write_file_atomic(dir / "t.tar",
                    write_mem({{"k/00000.a.txt", "hello"}, {"k/00000.b.bin", big}, {"k/00001.a.txt", ""}}));
  for (bool hash : {false, true}) {
    TarReaderOptions o;
    o.hash = hash;
    TarReader r(dir / "t.tar", o);
    TarMember m;
    std::string data;
    ASSERT_TRUE(r.next(m));
    EXPECT_EQ(m.name, "k/00000.a.txt");
    EXPECT_EQ(m.data_offset, 512u);
    r.read(data);
    EXPECT_EQ(data, "hello");
    ASSERT_TRUE(r.next(m));
    EXPECT_EQ(m.size, big.size());
    if (hash) {
      r.skip();
    } else {
      r.read(data);
      EXPECT_EQ(data, big);
    }
    ASSERT_TRUE(r.next(m));
    EXPECT_EQ(m.name, "k/00001.a.txt");
    EXPECT_EQ(m.size, 0u);
    EXPECT_FALSE(r.next(m));
    EXPECT_FALSE(r.next(m));
    if (hash) {
      EXPECT_EQ(r.file_sha256(), sha256_file(dir / "t.tar"));
    }
  }
}

// Archives made by Python's tarfile with hostile members.
TEST(TarReader, RejectsAbsolutePathsDotDotLinksAndOversizedMembers) {
  test::TempDir dir;
  const auto r = test::run_python(R"PY(
import io, sys, tarfile
out = sys.argv[1]
def make(name, members):
    with tarfile.open(out + "/" + name, "w", format=tarfile.USTAR_FORMAT) as tf:
        for m, data, kind in members:
            ti = tarfile.TarInfo(m)
            if kind == "sym":
                ti.type = tarfile.SYMTYPE; ti.linkname = "/etc/passwd"; tf.addfile(ti)
            elif kind == "dir":
                ti.type = tarfile.DIRTYPE; tf.addfile(ti)
            else:
                ti.size = len(data); tf.addfile(ti, io.BytesIO(data))
make("abs.tar", [("/etc/x.txt", b"x", "reg")])
make("dotdot.tar", [("a/../../x.txt", b"x", "reg")])
make("sym.tar", [("a/x.txt", b"", "sym")])
make("big.tar", [("a/x.bin", b"y" * 5000, "reg")])
make("dir.tar", [("a", b"", "dir"), ("a/x.txt", b"ok", "reg")])
with tarfile.open(out + "/pax.tar", "w", format=tarfile.PAX_FORMAT) as tf:
    ti = tarfile.TarInfo("a/" + "x" * 120 + ".txt"); ti.size = 1; tf.addfile(ti, io.BytesIO(b"x"))
)PY",
                                  "'" + dir.path().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto read_all = [&](const std::string& name, std::uint64_t max_bytes = 1 << 20) {
    TarReaderOptions o;
    o.max_member_bytes = max_bytes;
    TarReader t(dir / name, o);
    TarMember m;
    std::string data;
    std::vector<std::string> names;
    while (t.next(m)) {
      t.read(data);
      names.push_back(m.name + "=" + data);
    }
    return names;
  };
  auto message = [&](const std::string& name, std::uint64_t max_bytes = 1 << 20) -> std::string {
    try {
      read_all(name, max_bytes);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(message("abs.tar").find("absolute member path"), std::string::npos) << message("abs.tar");
  EXPECT_NE(message("dotdot.tar").find("'..'"), std::string::npos);
  EXPECT_NE(message("dotdot.tar").find("a/../../x.txt"), std::string::npos);
  EXPECT_NE(message("sym.tar").find("links are not allowed"), std::string::npos);
  EXPECT_NE(message("big.tar", 4096).find("above the limit"), std::string::npos);
  EXPECT_EQ(message("big.tar"), "no error");
  EXPECT_NE(message("pax.tar").find("extension record"), std::string::npos);
  EXPECT_EQ(read_all("dir.tar"), std::vector<std::string>{"a/x.txt=ok"});
}

TEST(TarReader, CorruptAndTruncatedArchives) {
  test::TempDir dir;
  std::string t = write_mem({{"k/00000.a.txt", std::string(2000, 'a')}, {"k/00000.b.txt", "b"}});
  std::string bad = t;
  bad[10] = 'Z';  // inside the first name: checksum mismatch
  write_file_atomic(dir / "bad.tar", bad);
  write_file_atomic(dir / "cut.tar", t.substr(0, 1500));
  write_file_atomic(dir / "noend.tar", t.substr(0, t.size() - 1024));
  write_file_atomic(dir / "junk.tar", std::string(2048, 'j'));
  auto drain = [&](const std::string& name) -> std::string {
    try {
      TarReader r(dir / name);
      TarMember m;
      std::string d;
      while (r.next(m)) r.read(d);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_NE(drain("bad.tar").find("checksum mismatch"), std::string::npos);
  EXPECT_NE(drain("cut.tar").find("truncated"), std::string::npos) << drain("cut.tar");
  EXPECT_NE(drain("noend.tar").find("no end-of-archive marker"), std::string::npos);
  EXPECT_NE(drain("junk.tar").find("checksum"), std::string::npos);
  EXPECT_EQ(code_of([&] { TarReader r(dir / "missing.tar"); }), ExitCode::kNoInput);
}

TEST(SampleReader, GroupsMembersAndChecksTheSchema) {
  test::TempDir dir;
  RawSample s;
  s.key = "Clip_Town01_Route1_Weather1/00007";
  for (std::size_t i = 0; i < kMemberCount; ++i) s.members[i] = "m" + std::to_string(i);
  {
    TarWriter w(dir / "ok.tar");
    write_sample(w, s);
    s.key = "Clip_Town01_Route1_Weather1/00008";
    write_sample(w, s);
    w.finish();
  }
  SampleReader r(dir / "ok.tar");
  RawSample got;
  ASSERT_TRUE(r.next(got));
  EXPECT_EQ(got.key, "Clip_Town01_Route1_Weather1/00007");
  EXPECT_EQ(got[Member::kTraj], "m11");
  ASSERT_TRUE(r.next(got, /*images=*/false));
  EXPECT_EQ(got[Member::kFront], "");
  EXPECT_EQ(got[Member::kMeta], "m1");
  EXPECT_FALSE(r.next(got));

  // Missing member, duplicate, non-contiguous sample, unknown extension.
  auto expect_error = [&](const std::vector<std::pair<std::string, std::string>>& members,
                          const std::string& what) {
    write_file_atomic(dir / "x.tar", write_mem(members));
    try {
      SampleReader x(dir / "x.tar");
      RawSample y;
      while (x.next(y)) {
      }
      ADD_FAILURE() << "no error for " << what;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::vector<std::pair<std::string, std::string>> one;
  for (std::string_view e : kMemberExtensions) one.emplace_back("c/00001." + std::string(e), "x");
  auto missing = one;
  missing.pop_back();
  expect_error(missing, "c/00001.traj.npy: sample lacks this member");
  auto dup = one;
  dup.insert(dup.begin() + 1, dup[0]);
  expect_error(dup, "duplicate member");
  auto split = one;
  split.insert(split.begin() + 5, {"d/00002.boxes.npy", "x"});
  expect_error(split, "sample lacks");
  auto unknown = one;
  unknown[3].first = "c/00001.lidar.laz";
  expect_error(unknown, "unknown member extension 'lidar.laz'");
  auto dotted = one;
  for (auto& m : dotted) m.first = "c.v2/00001." + m.first.substr(8);
  expect_error(dotted, "no dots");
}

TEST(SampleKey, NoDotsAndFitsTheNameField) {
  EXPECT_EQ(sample_key("Accident_Town03_Route101_Weather23", 5), "Accident_Town03_Route101_Weather23/00005");
  EXPECT_EQ(sample_key("A", 123456), "A/123456");
  EXPECT_THROW(sample_key("bad.name", 1), Error);
  EXPECT_THROW(sample_key(std::string(90, 'a'), 1), Error);
  EXPECT_THROW(sample_key("a/b", 1), Error);
  EXPECT_FALSE(key_problem("x/00001").size());
}

}  // namespace
}  // namespace dmoe::shards
