// One per-clip label file (drivemoe-implementation.md §2.1, §3.1; fixtures
// ../shared/fixtures/drivemoe-camera-labels/): a JSON object mapping every
// anno frame index "0" … "N-1" (each once) to the frame's value, a label
// string (camera_labels/, scenario_labels/, the single-label schemes) or a
// list of labels (multi-label schemes: b2d5).
//
// Written exactly as Python's json.dumps(d, indent=4) writes it: keys in
// order, 4-space indent, ",\n" between members, no trailing newline, "{}"
// when empty; lists nested in the same layout, "[]" when empty.
//
// In memory (LabelFile) every frame holds its labels in file order: one for a
// string value, any number for a list. A multi-label frame without a label is
// an empty list, never a "NONE" string; multi_label_key() gives the one
// string a combination of labels is stored under where a single class name is
// needed (the shards' class of a b2d5 frame: "Merging+Traffic_Signs", "NONE").
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::labels {

std::string format_label_file(std::span<const std::string_view> labels);
std::string format_multi_label_file(std::span<const std::vector<std::string>> labels);

// What a reader asks of a file's values.
enum class LabelValues : std::uint8_t { kAny, kStrings, kLists };

struct LabelFileShape {
  std::optional<std::size_t> frames;       // the clip's anno frame count: Error(field "frames") otherwise
  LabelValues values = LabelValues::kAny;  // a value of another kind is Error(field "\"<k>\"")
};

class LabelFile {
 public:
  std::size_t size() const { return list_.size(); }  // frames
  bool empty() const { return list_.empty(); }
  bool is_list(std::size_t frame) const { return list_[frame]; }
  // The frame's labels (one for a string value).
  std::span<const std::string> labels(std::size_t frame) const {
    return {labels_.data() + begin_[frame], begin_[frame + 1] - begin_[frame]};
  }
  // The frame's label string; only for a string value (!is_list(frame)).
  const std::string& label(std::size_t frame) const { return labels_[begin_[frame]]; }
  // Every frame's value as one string: its label, or for a list its multi_label_key().
  std::vector<std::string> strings() const;

 private:
  friend LabelFile parse_label_file(std::string text, std::string_view source, const LabelFileShape& shape);
  std::vector<std::string> labels_;   // every label, frame by frame
  std::vector<std::uint32_t> begin_;  // frame k: labels_[begin_[k], begin_[k + 1])
  std::vector<bool> list_;            // frame k's value is a list
};

// Error(kDataErr, source, field) for a file of another shape: "<root>" (not an
// object), "frames" (wrong count), "\"<k>\"" (a key that is no frame index,
// one outside 0..N-1 or listed twice, a value of the wrong kind),
// "\"<k>\"[<j>]" (a list element that is no string); JSON syntax errors as
// json::Document reports them.
LabelFile parse_label_file(std::string text, std::string_view source, const LabelFileShape& shape = {});
// Error(kNoInput) when the file is missing.
LabelFile read_label_file(const std::filesystem::path& path, const LabelFileShape& shape = {});

// The class string of a combination of labels: joined with '+' in order, "NONE" for none.
inline constexpr std::string_view kNoLabels = "NONE";
std::string multi_label_key(std::span<const std::string> labels);

}  // namespace dmoe::labels
