// The torch-free core of the training loader: streams shards, shuffles,
// decodes JPEGs on worker threads, and yields samples in an order that depends
// only on (options, epoch) — never on thread timing.
//
// Work split (each sample exactly once per epoch across ranks × workers):
//   1. the shard list is permuted by a SplitMix64 of (seed, epoch) (same on every rank);
//   2. rank r takes permuted positions p with p % world_size == r;
//   3. worker w of that rank takes the rank's positions q with q % workers == w.
// Each worker reads its shards in that order through its own shuffle buffer
// (WebDataset-style: once full, each new sample replaces a random one that is
// emitted; the rest drains in random order) seeded by (seed, epoch, rank,
// worker), decodes, and queues the result. next() takes one sample from each
// worker in turn (round robin, skipping finished workers), so the sequence is
// deterministic. Keep shards >= ranks × workers, or some workers idle.
//
// Decoding: libjpeg-turbo DCT-domain scaling to the smallest size >= the
// target, then INTER_AREA resize (image_codec.h); with `augment`, the
// DriveMoE augmentation with parameters drawn from (seed, epoch, key, view).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "dmoe/shards/clip_samples.h"
#include "dmoe/shards/sample.h"

namespace dmoe::shards {

enum class ImageOutput : std::uint8_t {
  kNone,      // no decode (arrays and labels only)
  kUint8HWC,  // views × H × W × 3, RGB bytes
  kFloatCHW,  // views × 3 × H × W, x / 127.5 - 1 (DM: /255 then (x - 0.5) / 0.5)
};
enum class Decoder : std::uint8_t {
  kTurboScaled,  // libjpeg-turbo with DCT scaling (default)
  kOpenCvFull,   // full-size decode (cv::imdecode's pixels), then cv::resize (the benchmark baseline)
};

struct StreamOptions {
  std::vector<std::filesystem::path> shards;  // e.g. Manifest::shard_paths("train")
  int rank = 0, world_size = 1;
  int workers = 2;
  std::size_t shuffle_buffer = 128;  // samples per worker; <= 1 keeps the file order
  bool shuffle_shards = true;
  std::uint64_t seed = 0;
  int width = 224, height = 224;
  ImageOutput images = ImageOutput::kFloatCHW;
  Decoder decoder = Decoder::kTurboScaled;
  bool augment = false;
  std::vector<Member> views{kViews.begin(), kViews.end()};  // which images, in this order
  std::size_t queue_capacity = 8;                           // decoded samples queued per worker

  // Error(kUsage = 64) naming the field: 0 <= rank < world_size, workers >= 1,
  // queue_capacity >= 1, and (unless images is kNone) width and height in
  // 1..16384 with at least one view. SampleStream's constructor and
  // assignment() call it.
  void validate() const;
};

struct StreamSample {
  std::string key;
  std::array<float, kHistoryFrames * kStateDim> state{};
  std::array<float, 2> nav{};
  std::vector<float> traj;   // [H][2]
  std::vector<float> boxes;  // [K][H][6]
  std::size_t box_count = 0;
  int horizon = 0;
  int camera_id = 0;
  std::vector<int> skill_ids;        // meta.json "skills" in order (manifest scheme order)
  std::vector<std::uint8_t> pixels;  // kUint8HWC
  std::vector<float> fpixels;        // kFloatCHW
  std::string meta;                  // meta.json text
};

class SampleStream {
 public:
  explicit SampleStream(StreamOptions options);
  ~SampleStream();
  SampleStream(const SampleStream&) = delete;
  SampleStream& operator=(const SampleStream&) = delete;

  // Starts (or restarts) epoch `epoch`; a running epoch is stopped first.
  void start_epoch(std::uint64_t epoch);
  // The next sample of the epoch; false at its end. Rethrows a worker's error
  // (Error(kDataErr, shard, member, ...) for a bad shard).
  bool next(StreamSample& out);

  const StreamOptions& options() const { return opt_; }
  // Shard indices (into options.shards) per worker of this rank, in read order
  // (o.validate() first).
  static std::vector<std::vector<std::size_t>> assignment(const StreamOptions& o, std::uint64_t epoch);

 private:
  struct Worker;
  static std::vector<std::vector<std::size_t>> plan(const StreamOptions& o, std::uint64_t epoch);
  void stop();
  StreamOptions opt_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::vector<std::size_t> active_;
  std::size_t turn_ = 0;
};

// kFloatCHW's values from kUint8HWC's: `pixels` RGB byte triples (HWC) to
// three planes (CHW) of x / 127.5 - 1.
void rgb_to_unit_chw(const std::uint8_t* hwc, std::size_t pixels, float* chw);

// Decodes one raw sample (arrays, meta, images) as a worker does.
void decode_sample(const RawSample& raw, const StreamOptions& o, std::uint64_t epoch, StreamSample& out,
                   const std::string& source);

}  // namespace dmoe::shards
