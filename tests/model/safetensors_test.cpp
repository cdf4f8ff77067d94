// The safetensors format without torch: reader checks, the reference
// writer's layout, files exchanged with numpy (tests/model/py), sharded
// checkpoints.
#include "dmoe/model/safetensors.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <bit>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "dmoe/core/error.h"
#include "safetensors_support.h"
#include "test_support.h"

namespace dmoe::model {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::string le64(std::uint64_t n) {
  std::string s;
  for (int i = 0; i < 8; ++i, n >>= 8) s.push_back(static_cast<char>(n & 0xFF));
  return s;
}

void put(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f << bytes;
}

// A file of: the u64 length (of `header` unless given), `header`, `data`.
fs::path raw_file(const TempDir& dir, const std::string& header, const std::string& data,
                  std::optional<std::uint64_t> length = std::nullopt) {
  const fs::path p = dir / "t.safetensors";
  put(p, le64(length.value_or(header.size())) + header + data);
  return p;
}

// open(file) must throw Error(kDataErr) naming the file and `field`, with
// `part` in the message.
void expect_refused(const fs::path& file, const std::string& field, const std::string& part) {
  test::expect_data_error([&] { SafetensorsFile::open(file); }, field, {part}, file.string());
}

const std::string kEntryA = R"("a":{"dtype":"F32","shape":[2],"data_offsets":[0,8]})";

std::string f32_bytes(std::initializer_list<float> v) {
  std::string s(v.size() * 4, '\0');
  std::memcpy(s.data(), std::data(v), s.size());
  return s;
}

TEST(ModelSafetensors, AcceptsAValidFileWithPaddingRankZeroAndEmptyTensors) {
  TempDir dir;
  const std::string h = R"({"__metadata__":{"k":"v"},"z":{"dtype":"F32","shape":[],"data_offsets":[8,12]},)"
                        R"("e":{"dtype":"I64","shape":[0,4],"data_offsets":[8,8]},)" +
                        kEntryA + "}   ";
  const auto f = SafetensorsFile::open(raw_file(dir, h, f32_bytes({1.f, 2.f, 3.f})));
  ASSERT_EQ(f.tensors().size(), 3u);
  EXPECT_EQ(f.tensors()[0].name, "a");  // sorted by data_offsets
  EXPECT_EQ(f.tensors()[1].name, "e");
  EXPECT_EQ(f.tensors()[2].name, "z");
  EXPECT_TRUE(f.tensors()[2].shape.empty());
  EXPECT_EQ(f.tensors()[2].numel(), 1);
  EXPECT_EQ(f.tensors()[1].numel(), 0);
  ASSERT_EQ(f.metadata().size(), 1u);
  EXPECT_EQ(f.metadata()[0], (std::pair<std::string, std::string>{"k", "v"}));
  EXPECT_EQ(f.read(*f.find("z")), f32_bytes({3.f}));
  EXPECT_EQ(f.read(*f.find("a")), f32_bytes({1.f, 2.f}));
  EXPECT_EQ(f.read(*f.find("e")), "");
  EXPECT_EQ(f.header().data_start(), 8 + h.size());
}

TEST(ModelSafetensors, AcceptsAnEmptyHeaderAndSubByteDtypes) {
  TempDir dir;
  EXPECT_TRUE(SafetensorsFile::open(raw_file(dir, "{}      ", "")).tensors().empty());
  const auto f =
      SafetensorsFile::open(raw_file(dir, R"({"q":{"dtype":"F4","shape":[4],"data_offsets":[0,2]}})", "ab"));
  EXPECT_EQ(f.tensors()[0].dtype, Dtype::kF4);
  expect_refused(raw_file(dir, R"({"q":{"dtype":"F4","shape":[3],"data_offsets":[0,2]}})", "ab"), "q.shape",
                 "not a whole number of bytes");
}

TEST(ModelSafetensors, RefusesBadLengths) {
  TempDir dir;
  const fs::path p = dir / "short.safetensors";
  put(p, "abcde");
  expect_refused(p, "header length", "shorter than the 8-byte");
  const std::string h = "{" + kEntryA + "}";
  expect_refused(raw_file(dir, h, f32_bytes({1, 2}), 1000), "header length", "past the end");
  expect_refused(raw_file(dir, h, f32_bytes({1, 2}), 100'000'001), "header length", "above the limit");
  expect_refused(raw_file(dir, h, f32_bytes({1})), "data_offsets", "(truncated)");
  expect_refused(raw_file(dir, h, f32_bytes({1, 2}) + "x"), "data_offsets", "(trailing bytes)");
}

TEST(ModelSafetensors, RefusesABadHeaderText) {
  TempDir dir;
  const std::string data = f32_bytes({1, 2});
  expect_refused(raw_file(dir, " {" + kEntryA + "}", data), "header", "does not start with '{'");
  expect_refused(raw_file(dir, "[" + kEntryA + "]", data), "header", "does not start with '{'");
  expect_refused(raw_file(dir, "{\"a\xff\":1}", data), "header", "UTF-8");
  // Not JSON, and padding that is not spaces (the parser names line and column).
  for (const std::string& h : {std::string(R"({"a":})"), "{" + kEntryA + "}" + std::string(3, '\0')}) {
    try {
      SafetensorsFile::open(raw_file(dir, h, data));
      ADD_FAILURE() << "accepted: " << h;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ExitCode::kDataErr);
      EXPECT_EQ(e.file(), (dir / "t.safetensors").string());
    }
  }
}

TEST(ModelSafetensors, RefusesLyingOffsets) {
  TempDir dir;
  const std::string b_hole = R"("b":{"dtype":"F32","shape":[2],"data_offsets":[12,20]})";
  expect_refused(raw_file(dir, "{" + kEntryA + "," + b_hole + "}", std::string(20, 'x')), "b.data_offsets",
                 "hole: bytes 8..12");
  const std::string b_over = R"("b":{"dtype":"F32","shape":[2],"data_offsets":[4,12]})";
  expect_refused(raw_file(dir, "{" + kEntryA + "," + b_over + "}", std::string(12, 'x')), "b.data_offsets",
                 "overlaps tensor 'a'");
  expect_refused(
      raw_file(dir, R"({"a":{"dtype":"F32","shape":[3],"data_offsets":[0,8]}})", std::string(8, 'x')),
      "a.data_offsets", "holds 8 bytes, but F32 [3] needs 12");
  expect_refused(
      raw_file(dir, R"({"a":{"dtype":"F32","shape":[2],"data_offsets":[4,12]}})", std::string(12, 'x')),
      "a.data_offsets", "hole: bytes 0..4");
  expect_refused(
      raw_file(dir, R"({"a":{"dtype":"F32","shape":[0],"data_offsets":[8,0]}})", std::string(8, 'x')),
      "a.data_offsets", "END before BEGIN");
  expect_refused(raw_file(dir,
                          R"({"a":{"dtype":"U8","shape":[281474976710655,281474976710655],)"
                          R"("data_offsets":[0,0]}})",
                          ""),
                 "a.shape", "overflows");
}

TEST(ModelSafetensors, RefusesBadEntries) {
  TempDir dir;
  const std::string data = f32_bytes({1, 2});
  auto one = [&](const std::string& entry) { return raw_file(dir, R"({"a":)" + entry + "}", data); };
  expect_refused(one(R"({"dtype":"F128","shape":[2],"data_offsets":[0,8]})"), "a.dtype",
                 "unknown dtype 'F128'");
  expect_refused(one(R"({"dtype":"F32","shape":[2],"data_offsets":[0,8],"extra":1})"), "a.extra",
                 "unknown key");
  expect_refused(one(R"({"dtype":"F32","data_offsets":[0,8]})"), "a.shape", "missing");
  expect_refused(one(R"({"dtype":"F32","dtype":"F32","shape":[2],"data_offsets":[0,8]})"), "a.dtype",
                 "duplicate key");
  expect_refused(one(R"({"dtype":"F32","shape":[-2],"data_offsets":[0,8]})"), "a.shape", "0..2^48-1");
  expect_refused(one(R"({"dtype":"F32","shape":[2.0],"data_offsets":[0,8]})"), "a.shape", "0..2^48-1");
  expect_refused(one(R"({"dtype":"F32","shape":[2],"data_offsets":[0,281474976710656]})"), "a.data_offsets",
                 "0..2^48-1");
  expect_refused(one(R"({"dtype":"F32","shape":[2],"data_offsets":[0]})"), "a.data_offsets", "[BEGIN, END]");
  expect_refused(one("3"), "a", "expected an object");
  expect_refused(raw_file(dir, "{" + kEntryA + "," + kEntryA + "}", data), "a", "duplicate key");
}

TEST(ModelSafetensors, RefusesNonStringMetadata) {
  TempDir dir;
  const std::string data = f32_bytes({1, 2});
  expect_refused(raw_file(dir, R"({"__metadata__":{"format":"pt","n":1},)" + kEntryA + "}", data),
                 "__metadata__.n", "expected a string, got number");
  expect_refused(raw_file(dir, R"({"__metadata__":{"x":{"y":"z"}},)" + kEntryA + "}", data), "__metadata__.x",
                 "got object");
  expect_refused(raw_file(dir, R"({"__metadata__":"pt",)" + kEntryA + "}", data), "__metadata__", "object");
  expect_refused(raw_file(dir, R"({"__metadata__":{},"__metadata__":{},)" + kEntryA + "}", data),
                 "__metadata__", "duplicate key");
}

TEST(ModelSafetensors, RefusesFifosFoldersAndMissingFiles) {
  TempDir dir;
  const fs::path fifo = dir / "fifo.safetensors";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  expect_refused(fifo, "", "not a regular file");  // returns at once: no writer is needed
  expect_refused(dir.path(), "", "not a regular file");
  try {
    SafetensorsFile::open(dir / "absent.safetensors");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
  }
}

TEST(ModelSafetensors, WriterFollowsTheReferenceLayout) {
  const std::string data = f32_bytes({0, 1, 2, 3, 4, 5});
  const std::string out = serialize_safetensors({{"attn.0", Dtype::kF32, {1, 2, 3}, data}});
  const std::string json =
      R"({"__metadata__":{"format":"pt"},"attn.0":{"dtype":"F32","shape":[1,2,3],"data_offsets":[0,24]}})";
  const std::string header = json + std::string((8 - json.size() % 8) % 8, ' ');
  EXPECT_EQ(out, le64(header.size()) + header + data);
}

TEST(ModelSafetensors, WriterSortsByAlignmentThenNameAndRoundTrips) {
  TempDir dir;
  const std::string i64(16, '\x01'), f32a(8, '\x02'), f32b(4, '\x03'), bf16(6, '\x04'), b(3, '\x01');
  const std::vector<TensorBytes> in{{"b", Dtype::kF32, {1}, f32b},
                                    {"a", Dtype::kF32, {2}, f32a},
                                    {"e", Dtype::kBool, {3}, b},
                                    {"d", Dtype::kBF16, {3}, bf16},
                                    {"c", Dtype::kI64, {2, 1}, i64}};
  const fs::path p = dir / "sub" / "w.safetensors";
  write_safetensors(p, in, {{"step", "3"}});
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir / "sub")) files += e.is_regular_file();
  EXPECT_EQ(files, 1);  // no temp file left behind
  const auto f = SafetensorsFile::open(p);
  std::vector<std::string> order;
  for (const auto& t : f.tensors()) {
    order.push_back(t.name);
    EXPECT_EQ(t.begin % (dtype_bits(t.dtype) / 8), 0u) << t.name;
  }
  EXPECT_EQ(order, (std::vector<std::string>{"c", "a", "b", "d", "e"}));
  EXPECT_EQ(f.header().header_bytes % 8, 0u);
  EXPECT_EQ(f.metadata(), (Metadata{{"format", "pt"}, {"step", "3"}}));
  for (const auto& t : in) {
    const TensorInfo* info = f.find(t.name);
    ASSERT_NE(info, nullptr);
    EXPECT_EQ(info->dtype, t.dtype);
    EXPECT_EQ(info->shape, t.shape);
    EXPECT_EQ(f.read(*info), t.bytes);
  }
  EXPECT_EQ(SafetensorsFile::open(dir / "sub" / "w.safetensors").metadata().size(), 2u);
  // A caller's "format" replaces "pt".
  const auto s = serialize_safetensors({}, {{"format", "mlx"}});
  EXPECT_NE(s.find(R"({"__metadata__":{"format":"mlx"}})"), std::string::npos);
}

TEST(ModelSafetensors, WriterRefusesDuplicatesAndWrongSizes) {
  const std::string four(4, 'x');
  auto refused = [](const std::vector<TensorBytes>& t, const std::string& field, const std::string& part) {
    test::expect_data_error([&] { serialize_safetensors(t, {}, "out.safetensors"); }, field, {part},
                            "out.safetensors");
  };
  refused({{"a", Dtype::kF32, {1}, four}, {"a", Dtype::kI32, {1}, four}}, "a", "duplicate");
  refused({{"a", Dtype::kF32, {2}, four}}, "a", "4 bytes given, F32 [2] needs 8");
  refused({{"__metadata__", Dtype::kF32, {1}, four}}, "__metadata__", "not a valid tensor name");
  refused({{"a", Dtype::kF32, {-1}, four}}, "a.shape", "out of range");
}

TEST(ModelSafetensors, ReadsAFileWrittenByNumpy) {
  TempDir dir;
  const fs::path p = dir / "np.safetensors";
  const auto r = test::run_safetensors_np("values '" + p.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto f = SafetensorsFile::open(p);
  EXPECT_EQ(f.metadata(), (Metadata{{"format", "pt"}, {"note", "written by numpy"}}));
  auto bytes = [&](const char* name, Dtype dtype, std::vector<std::int64_t> shape) {
    const TensorInfo* t = f.find(name);
    EXPECT_NE(t, nullptr) << name;
    if (!t) return std::string();
    EXPECT_EQ(t->dtype, dtype) << name;
    EXPECT_EQ(t->shape, shape) << name;
    return f.read(*t);
  };
  EXPECT_EQ(bytes("f32", Dtype::kF32, {2, 3}), f32_bytes({-1.5f, 0.f, 0.25f, 3.5f, 1e-3f, 65504.f}));
  const std::uint16_t f16[] = {0x3C00, 0xC100, 0x2E66, 0x7BFF, 0x0001};  // 1, -2.5, 0.1, 65504, 2^-24
  EXPECT_EQ(bytes("f16", Dtype::kF16, {5}), std::string(reinterpret_cast<const char*>(f16), sizeof f16));
  const std::uint16_t bf16[] = {0x3F80, 0xC049, 0x3C00, 0x4380};  // 1, -3.140625, 2^-7, 256
  EXPECT_EQ(bytes("bf16", Dtype::kBF16, {2, 2}),
            std::string(reinterpret_cast<const char*>(bf16), sizeof bf16));
  const std::int64_t i64[] = {-(std::int64_t{1} << 40), 0, (std::int64_t{1} << 62) + 1};
  EXPECT_EQ(bytes("i64", Dtype::kI64, {3}), std::string(reinterpret_cast<const char*>(i64), sizeof i64));
  const std::int32_t i32[] = {-7, 2147483647};
  EXPECT_EQ(bytes("i32", Dtype::kI32, {2}), std::string(reinterpret_cast<const char*>(i32), sizeof i32));
  EXPECT_EQ(bytes("u8", Dtype::kU8, {3}), std::string("\x00\x07\xff", 3));
  EXPECT_EQ(bytes("bool", Dtype::kBool, {4}), std::string("\x01\x00\x00\x01", 4));
  EXPECT_EQ(bytes("scalar", Dtype::kF32, {}), f32_bytes({42.f}));
  EXPECT_EQ(bytes("empty", Dtype::kF32, {0, 3}), "");
}

TEST(ModelSafetensors, NumpyReadsAFileWrittenHere) {
  TempDir dir;
  const fs::path p = dir / "cpp.safetensors";
  const std::uint16_t bf16[] = {0x3F80, 0xC049};
  const std::int64_t i64[] = {-5, std::int64_t{1} << 53};
  const std::string u16(reinterpret_cast<const char*>(bf16), sizeof bf16);
  const std::string i64s(reinterpret_cast<const char*>(i64), sizeof i64);
  write_safetensors(p,
                    {{"w", Dtype::kF32, {2, 2}, f32_bytes({0.1f, -2.f, 3.25f, 1e-30f})},
                     {"h", Dtype::kBF16, {2}, u16},
                     {"n", Dtype::kI64, {2}, i64s},
                     {"m", Dtype::kBool, {2}, std::string("\x01\x00", 2)}},
                    {{"step", "7"}});
  const auto r = test::run_safetensors_np("dump '" + p.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["__metadata__"], (nlohmann::json{{"format", "pt"}, {"step", "7"}}));
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& t : j["tensors"]) by_name[t["name"]] = t;
  ASSERT_EQ(by_name.size(), 4u);
  EXPECT_EQ(by_name["w"]["dtype"], "F32");
  EXPECT_EQ(by_name["w"]["shape"], (nlohmann::json{2, 2}));
  std::vector<float> w;
  for (double d : by_name["w"]["values"].get<std::vector<double>>()) w.push_back(static_cast<float>(d));
  EXPECT_EQ(w, (std::vector<float>{0.1f, -2.f, 3.25f, 1e-30f}));
  EXPECT_EQ(by_name["h"]["values"], (nlohmann::json{1.0, -3.140625}));
  EXPECT_EQ(by_name["n"]["values"], (nlohmann::json{-5, std::int64_t{1} << 53}));
  EXPECT_EQ(by_name["m"]["values"], (nlohmann::json{true, false}));
}

TEST(ModelSafetensors, ShardedCheckpointThroughItsIndex) {
  TempDir dir;
  const std::string four(4, 'x');
  write_safetensors(dir / "m-1.safetensors", {{"a", Dtype::kF32, {1}, four}, {"b", Dtype::kF32, {1}, four}});
  write_safetensors(dir / "m-2.safetensors", {{"c", Dtype::kI32, {1}, four}});
  const fs::path index = dir / "model.safetensors.index.json";
  auto write_index = [&](const std::string& map) {
    put(index, R"({"metadata":{"total_size":12},"weight_map":{)" + map + "}}");
  };
  write_index(R"("a":"m-1.safetensors","c":"m-2.safetensors","b":"m-1.safetensors")");
  EXPECT_TRUE(is_safetensors_index(index));
  EXPECT_FALSE(is_safetensors_index(dir / "m-1.safetensors"));
  const auto c = SafetensorsCheckpoint::open(index);
  ASSERT_EQ(c.files().size(), 2u);
  EXPECT_EQ(c.tensors().size(), 3u);
  ASSERT_NE(c.find("c"), nullptr);
  EXPECT_EQ(c.find("c")->file->path(), (dir / "m-2.safetensors").string());
  EXPECT_EQ(c.find("zz"), nullptr);

  auto refused = [&](const std::string& field, const std::string& part) {
    test::expect_data_error([&] { SafetensorsCheckpoint::open(index); }, field, {part}, index.string());
  };
  write_index(R"("a":"m-1.safetensors","c":"m-1.safetensors","b":"m-1.safetensors")");
  refused("weight_map.c", "not in its shard");
  write_index(R"("a":"m-1.safetensors","c":"m-2.safetensors")");
  refused("weight_map", "tensor 'b'");
  write_index(R"("a":"../m-1.safetensors")");
  refused("weight_map.a", "not a relative name");
  write_index(R"("a":"m-1.safetensors","a":"m-1.safetensors")");
  refused("weight_map.a", "duplicate key");
  // A list of files is one name space; a name in two files is refused.
  const auto both = SafetensorsCheckpoint::open({dir / "m-1.safetensors", dir / "m-2.safetensors"});
  EXPECT_EQ(both.tensors().size(), 3u);
  test::expect_data_error(
      [&] {
        SafetensorsCheckpoint::open({dir / "m-1.safetensors", dir / "m-1.safetensors"});
      },
      "a", {"also in"});
}

}  // namespace
}  // namespace dmoe::model
