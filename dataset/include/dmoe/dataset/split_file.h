// The official clip lists and splits (../shared/reference/bench2drive-format.md §1.1, §1.2):
//  - SplitFile: Zoo data/splits/bench2drive_base_train_val_split.json,
//      {"val": ["v1/<ClipName>", …]} — an object of split name -> array of clip
//      paths (the official file has only "val", 50 clips; Zoo trains on the
//      rest of Base, see clips_outside()).
//  - ClipList: B2D docs/bench2drive_{mini_10,base_1000,full+sup_13638}.json,
//      {"<ClipName>.tar.gz": {"sha256": "<64 hex>", "size": <bytes>}, …}.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/core/ordered_json.h"
#include "dmoe/dataset/clip_name.h"

namespace dmoe::dataset {

struct SplitEntry {
  std::string raw;  // as written, e.g. "v1/TJunction_Town06_Route306_Weather20"
  ClipName name;
};

struct Split {
  std::string name;               // "val", "train", …
  std::vector<SplitEntry> clips;  // document order
};

class SplitFile {
 public:
  // Error(kNoInput) for a missing file; Error(kDataErr, file, field) for bad
  // JSON, a non-object root, a non-array split, a non-string entry, an entry
  // that is no clip name (tolerant mode: truncated names pass with a note),
  // or a clip listed twice (strict) — tolerant mode records a note instead.
  static SplitFile load(const std::filesystem::path& path, ParseMode mode = ParseMode::kStrict);
  static SplitFile parse(std::string_view text, std::string source, ParseMode mode = ParseMode::kStrict);

  const std::string& source() const { return source_; }
  const std::vector<Split>& splits() const { return splits_; }
  const Split* find(std::string_view split) const;  // nullptr when absent
  // Name of the split that lists a clip (bare name, prefix/suffix tolerated);
  // empty when none.
  std::string split_of(std::string_view clip) const;
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string source_;
  std::vector<Split> splits_;
  std::map<std::string, std::string, std::less<>> split_by_clip_;
  std::vector<std::string> notes_;
};

struct ClipListEntry {
  std::string key;  // as written, e.g. "Accident_Town03_Route156_Weather0.tar.gz"
  ClipName name;
  std::string sha256;      // 64 lowercase hex digits
  std::uint64_t size = 0;  // bytes of the archive
};

class ClipList {
 public:
  // Errors as SplitFile; additionally sha256 must be 64 hex digits and size a
  // non-negative integer.
  static ClipList load(const std::filesystem::path& path, ParseMode mode = ParseMode::kStrict);
  static ClipList parse(std::string_view text, std::string source, ParseMode mode = ParseMode::kStrict);

  const std::string& source() const { return source_; }
  const std::vector<ClipListEntry>& entries() const { return entries_; }
  std::size_t size() const { return entries_.size(); }
  // By bare clip name (prefix/suffix tolerated); nullptr when absent.
  const ClipListEntry* find(std::string_view clip) const;
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string source_;
  std::vector<ClipListEntry> entries_;
  std::map<std::string, std::size_t, std::less<>> by_name_;
  std::vector<std::string> notes_;
};

// Bare names of the clips of `list` that no split of `split` lists, in list
// order (Zoo's implicit train set = Base minus val).
std::vector<std::string> clips_outside(const ClipList& list, const SplitFile& split);

// {kind, path, splits{name: n}, scenarios{canonical type: n}, towns{…},
//  unknown_scenarios[], notes[]}
Json json_summary(const SplitFile& file);
// {kind, path, clips, total_size_bytes, scenarios{canonical type: n}, towns{…},
//  weathers{id: n}, unknown_scenarios[], notes[]}
Json json_summary(const ClipList& list);

}  // namespace dmoe::dataset
