// Anno-frame ingest benchmark on the real Bench2Drive frame, gzipped the way
// Bench2Drive writes it (Python gzip.open, compresslevel 9 = zlib level 9).
//
//   BM_ZlibInflate           zlib inflate of the .gz bytes, nothing else: the floor that
//                            Python's json.load(gzip.open(p)) also pays
//   BM_LibdeflateInflate     dmoe::gunzip_into (libdeflate)
//   BM_ReadFileOnly          reading the .gz file (open/fstat/read/close, page cache)
//   BM_AnnoReaderRead        full ingest: file read + inflate + parse + typed AnnoFrame
//   BM_AnnoReaderReadInto    same, reusing the output frame's vectors
//   BM_AnnoReaderDecodeInto  inflate + parse + typed frame from the .gz bytes in memory
//                            (the same input as the zlib floor; no file system)
//   BM_JsonParseOnly         dmoe::json parse of the inflated text (incl. a 96 KB text copy)
//   BM_TypedConversionOnly   parsed DOM -> AnnoFrame
//
// Input: $DMOE_BENCH_ANNO_GZ (a .json.gz, as scripts/bench/anno_ingest.sh makes
// with Python), else the fixture compressed here with zlib level 9.
// Run: scripts/bench/anno_ingest.sh (prints the ratios against the targets).
#include <benchmark/benchmark.h>
#include <unistd.h>
#include <zlib.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "dmoe/core/json.h"
#include "dmoe/dataset/anno_reader.h"

namespace {
namespace fs = std::filesystem;

const fs::path kFixture = fs::path(DMOE_SHARED_DIR) / "fixtures/bench2drive/KimMinwoo1214_Bench2Drive_dataset_manage/"
                                                       "Scenario/Accident_Town03_Route24816_Weather25/00093.json";

// gzip member with zlib's deflate at level 9 (what Python's gzip module produces,
// header fields aside).
std::string zlib_gzip9(const std::string& in) {
  z_stream s{};
  if (deflateInit2(&s, 9, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY) != Z_OK) throw std::runtime_error("deflateInit2");
  std::string out(deflateBound(&s, in.size()) + 32, '\0');
  s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.data()));
  s.avail_in = static_cast<uInt>(in.size());
  s.next_out = reinterpret_cast<Bytef*>(out.data());
  s.avail_out = static_cast<uInt>(out.size());
  if (deflate(&s, Z_FINISH) != Z_STREAM_END) throw std::runtime_error("deflate");
  out.resize(s.total_out);
  deflateEnd(&s);
  return out;
}

struct Input {
  fs::path gz_path;
  std::string gz;    // compressed bytes
  std::string text;  // inflated JSON
  fs::path tmp_dir;  // when we wrote the file ourselves

  Input() {
    if (const char* p = std::getenv("DMOE_BENCH_ANNO_GZ"); p && *p) {
      gz_path = p;
      gz = dmoe::read_file(gz_path);
    } else {
      gz = zlib_gzip9(dmoe::read_file(kFixture));
      tmp_dir = fs::temp_directory_path() / ("dmoe-anno-bench-" + std::to_string(::getpid()));
      gz_path = tmp_dir / "00093.json.gz";
      dmoe::write_file_atomic(gz_path, gz);
    }
    text = dmoe::gunzip(gz, gz_path.string());
  }
  ~Input() {
    if (!tmp_dir.empty()) {
      std::error_code ec;
      fs::remove_all(tmp_dir, ec);
    }
  }
};

const Input& input() {
  static const Input in;
  return in;
}

void set_counters(benchmark::State& state) {
  state.SetItemsProcessed(state.iterations());
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * input().text.size()));
  state.counters["gz_bytes"] = static_cast<double>(input().gz.size());
  state.counters["json_bytes"] = static_cast<double>(input().text.size());
}

void BM_ZlibInflate(benchmark::State& state) {
  const Input& in = input();
  std::string out(in.text.size() + 1, '\0');
  z_stream s{};
  if (inflateInit2(&s, 15 + 16) != Z_OK) {
    state.SkipWithError("inflateInit2");
    return;
  }
  for (auto _ : state) {
    inflateReset(&s);
    s.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(in.gz.data()));
    s.avail_in = static_cast<uInt>(in.gz.size());
    s.next_out = reinterpret_cast<Bytef*>(out.data());
    s.avail_out = static_cast<uInt>(out.size());
    if (inflate(&s, Z_FINISH) != Z_STREAM_END || s.total_out != in.text.size()) {
      state.SkipWithError("inflate");
      break;
    }
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  inflateEnd(&s);
  set_counters(state);
}
BENCHMARK(BM_ZlibInflate);

void BM_LibdeflateInflate(benchmark::State& state) {
  const Input& in = input();
  std::string out;
  for (auto _ : state) {
    dmoe::gunzip_into(in.gz, "bench.json.gz", out);
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state);
}
BENCHMARK(BM_LibdeflateInflate);

void BM_ReadFileOnly(benchmark::State& state) {
  const Input& in = input();
  std::string buf;
  for (auto _ : state) {
    dmoe::read_file_into(in.gz_path, buf);
    benchmark::DoNotOptimize(buf.data());
  }
  set_counters(state);
}
BENCHMARK(BM_ReadFileOnly);

void BM_AnnoReaderRead(benchmark::State& state) {
  const Input& in = input();
  dmoe::dataset::AnnoReader reader;
  for (auto _ : state) {
    dmoe::dataset::AnnoFrame f = reader.read(in.gz_path);
    benchmark::DoNotOptimize(f.boxes.data());
  }
  set_counters(state);
}
BENCHMARK(BM_AnnoReaderRead);

void BM_AnnoReaderReadInto(benchmark::State& state) {
  const Input& in = input();
  dmoe::dataset::AnnoReader reader;
  dmoe::dataset::AnnoFrame f;
  for (auto _ : state) {
    reader.read_into(in.gz_path, f);
    benchmark::DoNotOptimize(f.boxes.data());
  }
  set_counters(state);
}
BENCHMARK(BM_AnnoReaderReadInto);

// Full ingest from the .gz bytes in memory (inflate + parse + typed frame):
// the same input as the zlib floor, no file system.
void BM_AnnoReaderDecodeInto(benchmark::State& state) {
  const Input& in = input();
  dmoe::dataset::AnnoReader reader;
  dmoe::dataset::AnnoFrame f;
  for (auto _ : state) {
    reader.decode_into(in.gz, "bench.json.gz", 93, f);
    benchmark::DoNotOptimize(f.boxes.data());
  }
  set_counters(state);
}
BENCHMARK(BM_AnnoReaderDecodeInto);

void BM_JsonParseOnly(benchmark::State& state) {
  const Input& in = input();
  dmoe::json::Document doc;
  std::string buf;
  for (auto _ : state) {
    buf.assign(in.text);  // parsing is in place; start from pristine text every time
    doc.reparse(std::move(buf), "bench.json");
    benchmark::DoNotOptimize(doc.root().size());
    buf = doc.release_text();
  }
  set_counters(state);
  state.counters["nodes"] = static_cast<double>(dmoe::json::Document::parse(in.text, "x").node_count());
}
BENCHMARK(BM_JsonParseOnly);

void BM_TypedConversionOnly(benchmark::State& state) {
  const Input& in = input();
  const dmoe::json::Document doc = dmoe::json::Document::parse(in.text, "bench.json");
  for (auto _ : state) {
    dmoe::dataset::AnnoFrame f = dmoe::dataset::anno_frame_from_json(doc.root(), "bench.json", 93);
    benchmark::DoNotOptimize(f.boxes.data());
  }
  set_counters(state);
}
BENCHMARK(BM_TypedConversionOnly);

void BM_TypedConversionInto(benchmark::State& state) {
  const Input& in = input();
  const dmoe::json::Document doc = dmoe::json::Document::parse(in.text, "bench.json");
  dmoe::dataset::AnnoFrame f;
  for (auto _ : state) {
    dmoe::dataset::anno_frame_from_json(doc.root(), "bench.json", 93, f);
    benchmark::DoNotOptimize(f.boxes.data());
  }
  set_counters(state);
}
BENCHMARK(BM_TypedConversionInto);

}  // namespace

BENCHMARK_MAIN();
