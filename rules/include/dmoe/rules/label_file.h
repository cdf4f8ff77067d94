// The upstream DriveMoE label-file format (drivemoe-implementation.md §2.1,
// §3.1; fixtures ../shared/fixtures/drivemoe-camera-labels/): one JSON object
// per clip mapping the frame-index string "0" … "N-1" (consecutive, ascending)
// to a label string, exactly as Python's json.dumps(d, indent=4) writes it:
// 4-space indent, ", " never at line ends but ",\n", no trailing newline,
// "{}" when empty. camera_labels/ and scenario_labels/ files use it; the
// multi-label b2d5 files map each frame to a list of strings instead (same
// json.dumps layout for the nested lists).
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace dmoe::rules {

std::string format_label_file(std::span<const std::string_view> labels);
std::string format_multi_label_file(const std::vector<std::vector<std::string>>& labels);

// Reads a single-label file and checks its shape: an object whose keys are
// exactly "0".."N-1" in order and whose values are strings. Throws
// Error(kDataErr, file, "key <k>" / "value of <k>", ...), Error(kNoInput) when missing.
std::vector<std::string> read_label_file(const std::filesystem::path& path);
std::vector<std::string> parse_label_file(std::string text, std::string_view source);

}  // namespace dmoe::rules
