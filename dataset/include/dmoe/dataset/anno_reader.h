// Reads Bench2Drive anno frames (anno/NNNNN.json.gz, or plain .json) into the
// typed AnnoFrame (../shared/reference/bench2drive-format.md §2).
//
// Strict on what §2 specifies, lenient on the rest: unknown extra fields are
// ignored; a missing required field or a wrong type is
// Error(kDataErr, file, "bounding_boxes[3].extent" / "sensors.CAM_FRONT.world2cam", message).
// Python's NaN/Infinity are accepted, and `null` for a float (speed, theta, ...;
// the docs say they "might be None") reads as NaN.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <string_view>

#include "dmoe/core/json.h"
#include "dmoe/dataset/anno_frame.h"

namespace dmoe::dataset {

// Largest inflated anno JSON accepted (a real frame is ~100 KB; 22 boxes).
inline constexpr std::uint64_t kMaxAnnoJsonBytes = std::uint64_t{256} << 20;

// Parses one frame from JSON text. `source` names the file in errors; `index`
// is the frame number (-1 when unknown).
AnnoFrame parse_anno_frame(std::string json_text, std::string_view source, int index = -1);

// Converts an already parsed document root into a typed frame (no I/O).
AnnoFrame anno_frame_from_json(json::Value root, std::string_view source, int index = -1);
// Same, into `out`, reusing its vectors' capacity.
void anno_frame_from_json(json::Value root, std::string_view source, int index, AnnoFrame& out);

// Reads `NNNNN.json.gz` (gzip, detected by its magic bytes) or plain `.json`.
// The index comes from the file name (-1 when it is not NNNNN.json[.gz]).
// Throws Error(kNoInput) for a missing file, Error(kDataErr) for bad data.
AnnoFrame read_anno_frame(const std::filesystem::path& p);

// Frame number of "NNNNN.json" / "NNNNN.json.gz" (any number of digits); -1 otherwise.
int anno_index_from_filename(std::string_view filename);

// Reusable reader for the hot path (millions of frames): keeps the file
// bytes, the inflated text and the JSON node arena between frames.
// Not thread-safe; use one per thread.
class AnnoReader {
 public:
  AnnoFrame read(const std::filesystem::path& p);
  // Same, into `out` (its vectors' capacity is reused).
  void read_into(const std::filesystem::path& p, AnnoFrame& out);

  // From the bytes of a frame file already in memory (e.g. a member of a
  // clip's .tar.gz): gzip (by magic bytes) or plain JSON. `source` names it
  // in errors; `index` is its frame number (-1 when unknown).
  AnnoFrame decode(std::string_view bytes, std::string_view source, int index = -1);
  void decode_into(std::string_view bytes, std::string_view source, int index, AnnoFrame& out);

 private:
  void convert_text(std::string_view source, int index, AnnoFrame& out);

  std::string file_;  // raw file bytes
  std::string text_;  // inflated JSON (moved into doc_ while parsing)
  json::Document doc_;
};

// A compact summary for `dmoe inspect` (nlohmann::ordered_json, i.e.
// dmoe::Json): ego pose/speed/heading, control, commands with names,
// box counts per class, emergency vehicles, traffic lights, sensors.
nlohmann::ordered_json json_summary(const AnnoFrame& f);

}  // namespace dmoe::dataset
