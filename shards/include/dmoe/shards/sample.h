// The shard sample schema (WebDataset conventions, ecosystem.md §1.6; content,
// drivemoe-implementation.md §4). One sample per current frame t; key
// "<clip>/<frame:05d>" (no dots). Members, written in this (sorted) order,
// every sample has all twelve:
//
//   boxes.npy           <f4 (K, H, 6)  future boxes of nearby actors (clip_samples.h)
//   meta.json           object, the same fields in every sample (README.md)
//   nav.npy             <f4 (2,)       far target point of frame t, ego frame
//   rgb_back.jpg        JPEG           CAM_BACK at t
//   rgb_back_left.jpg   JPEG           CAM_BACK_LEFT at t
//   rgb_back_right.jpg  JPEG           CAM_BACK_RIGHT at t
//   rgb_front.jpg       JPEG           CAM_FRONT at t
//   rgb_front_left.jpg  JPEG           CAM_FRONT_LEFT at t
//   rgb_front_prev.jpg  JPEG           CAM_FRONT at max(0, t-1)
//   rgb_front_right.jpg JPEG           CAM_FRONT_RIGHT at t
//   state.npy           <f4 (5, 10)    history tokens
//   traj.npy            <f4 (H, 2)     future waypoints, ego frame, 0.1 s apart
//
// JPEG bytes are the clip's files, untouched (unless the build re-encodes).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "dmoe/dataset/clip.h"
#include "dmoe/shards/tar_reader.h"
#include "dmoe/shards/tar_writer.h"

namespace dmoe::shards {

inline constexpr std::size_t kMemberCount = 12;
enum class Member : std::uint8_t {
  kBoxes,
  kMeta,
  kNav,
  kBack,
  kBackLeft,
  kBackRight,
  kFront,
  kFrontLeft,
  kFrontPrev,
  kFrontRight,
  kState,
  kTraj
};
inline constexpr std::array<std::string_view, kMemberCount> kMemberExtensions = {
    "boxes.npy",          "meta.json",           "nav.npy",       "rgb_back.jpg",
    "rgb_back_left.jpg",  "rgb_back_right.jpg",  "rgb_front.jpg", "rgb_front_left.jpg",
    "rgb_front_prev.jpg", "rgb_front_right.jpg", "state.npy",     "traj.npy"};
constexpr std::size_t member_index(Member m) { return static_cast<std::size_t>(m); }
std::optional<Member> member_from_extension(std::string_view ext);

// The seven images in model order (DM dataset.py: current front, previous
// front, then the five candidate views FL, FR, B, BL, BR, §2.1/§4).
inline constexpr std::size_t kViewCount = 7;
inline constexpr std::array<Member, kViewCount> kViews = {
    Member::kFront, Member::kFrontPrev, Member::kFrontLeft, Member::kFrontRight,
    Member::kBack,  Member::kBackLeft,  Member::kBackRight};
// The camera folder of an image member, and whether it is the t-1 frame.
dataset::Camera member_camera(Member image);
bool is_image(Member m);

// "<clip>/<frame:05d>"; Error(kDataErr, clip, "key", ...) when the clip name
// has characters outside [A-Za-z0-9_-] or the member names would pass 100 bytes.
std::string sample_key(std::string_view clip, long long frame);
// Empty when `key` is a valid sample key (no dots, [A-Za-z0-9_/-], fits 100 bytes with every extension).
std::string key_problem(std::string_view key);

// A sample's members, bytes in kMemberExtensions order.
struct RawSample {
  std::string key;
  std::array<std::string, kMemberCount> members;
  std::string& operator[](Member m) { return members[member_index(m)]; }
  const std::string& operator[](Member m) const { return members[member_index(m)]; }
};

void write_sample(TarWriter& tar, const RawSample& s);
// Same from views (member bytes in kMemberExtensions order).
void write_sample(TarWriter& tar, std::string_view key,
                  const std::array<std::string_view, kMemberCount>& members);
// Same, where a member with a non-null `files[i]` is that file's bytes, read
// straight into the shard (TarWriter::add_file), and the others are members[i].
void write_sample(TarWriter& tar, std::string_view key,
                  const std::array<std::string_view, kMemberCount>& members,
                  const std::array<const std::filesystem::path*, kMemberCount>& files);

// Reads samples back from a shard: groups consecutive members by key (the
// name up to the first dot of its last component, as WebDataset does).
// Error(kDataErr, shard, member, ...) for an unknown or duplicate extension,
// a sample missing a member, members of a key that are not contiguous, or a
// bad key. Optionally skips the image bytes (seek) when `images` is false.
class SampleReader {
 public:
  explicit SampleReader(const std::filesystem::path& shard, TarReaderOptions options = {});
  bool next(RawSample& out, bool images = true);
  TarReader& tar() { return tar_; }
  std::size_t samples() const { return count_; }

 private:
  TarReader tar_;
  TarMember pending_;
  bool have_pending_ = false;
  std::set<std::string, std::less<>> seen_;
  std::size_t count_ = 0;
};

}  // namespace dmoe::shards
