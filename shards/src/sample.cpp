#include "dmoe/shards/sample.h"

#include <cstdio>

#include "dmoe/core/error.h"

namespace dmoe::shards {

std::optional<Member> member_from_extension(std::string_view ext) {
  for (std::size_t i = 0; i < kMemberCount; ++i)
    if (kMemberExtensions[i] == ext) return static_cast<Member>(i);
  return std::nullopt;
}

dataset::Camera member_camera(Member m) {
  switch (m) {
    case Member::kFront:
    case Member::kFrontPrev:
      return dataset::Camera::kFront;
    case Member::kFrontLeft:
      return dataset::Camera::kFrontLeft;
    case Member::kFrontRight:
      return dataset::Camera::kFrontRight;
    case Member::kBack:
      return dataset::Camera::kBack;
    case Member::kBackLeft:
      return dataset::Camera::kBackLeft;
    case Member::kBackRight:
      return dataset::Camera::kBackRight;
    default:
      break;
  }
  throw Error(ExitCode::kSoftware, "", "member", "not an image member");
}

bool is_image(Member m) {
  for (Member v : kViews)
    if (v == m) return true;
  return false;
}

std::string key_problem(std::string_view key) {
  if (key.empty()) return "empty key";
  for (char c : key) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '/';
    if (!ok) return "key has a character outside [A-Za-z0-9_/-] (no dots: ecosystem.md §1.6 item 2)";
  }
  std::size_t longest = 0;
  for (std::string_view e : kMemberExtensions) longest = std::max(longest, e.size());
  if (key.size() + 1 + longest > tar::kMaxName)
    return "member names would exceed the 100-byte ustar name field";
  if (const std::string why = tar::member_name_problem(std::string(key) + ".x"); !why.empty()) return why;
  return {};
}

std::string sample_key(std::string_view clip, long long frame) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/%05lld", frame);
  std::string key = std::string(clip) + buf;
  for (char c : clip)
    if (c == '/') throw_data_error(std::string(clip), "key", "clip name contains '/'");
  if (const std::string why = key_problem(key); !why.empty()) throw_data_error(std::string(clip), "key", why);
  return key;
}

void write_sample(TarWriter& tar, std::string_view key,
                  const std::array<std::string_view, kMemberCount>& members,
                  const std::array<const std::filesystem::path*, kMemberCount>& files) {
  std::string name;
  for (std::size_t i = 0; i < kMemberCount; ++i) {
    name.assign(key);
    name += '.';
    name += kMemberExtensions[i];
    if (files[i])
      tar.add_file(name, *files[i]);
    else
      tar.add(name, members[i]);
  }
}

void write_sample(TarWriter& tar, std::string_view key,
                  const std::array<std::string_view, kMemberCount>& members) {
  write_sample(tar, key, members, {});
}

void write_sample(TarWriter& tar, const RawSample& s) {
  std::array<std::string_view, kMemberCount> views;
  for (std::size_t i = 0; i < kMemberCount; ++i) views[i] = s.members[i];
  write_sample(tar, s.key, views);
}

SampleReader::SampleReader(const std::filesystem::path& shard, TarReaderOptions options)
    : tar_(shard, options) {}

namespace {
// WebDataset's split: key = up to the first dot of the last path component.
bool split_member(std::string_view name, std::string_view& key, std::string_view& ext) {
  const std::size_t slash = name.rfind('/');
  const std::size_t dot = name.find('.', slash == std::string_view::npos ? 0 : slash + 1);
  if (dot == std::string_view::npos) return false;
  key = name.substr(0, dot);
  ext = name.substr(dot + 1);
  return true;
}
}  // namespace

bool SampleReader::next(RawSample& out, bool images) {
  std::array<bool, kMemberCount> have{};
  std::size_t got = 0;
  out.key.clear();
  const std::string& file = tar_.path();
  for (;;) {
    if (!have_pending_) {
      if (!tar_.next(pending_)) break;
      have_pending_ = true;
    }
    std::string_view key, ext;
    if (!split_member(pending_.name, key, ext))
      throw_data_error(file, pending_.name, "member name has no extension");
    if (got > 0 && key != out.key) break;  // next sample starts
    if (got == 0) {
      if (const std::string why = key_problem(key); !why.empty()) throw_data_error(file, pending_.name, why);
      if (seen_.count(key))
        throw_data_error(file, pending_.name,
                         "members of sample '" + std::string(key) + "' are not contiguous (key seen before)");
      out.key.assign(key);
    }
    const auto m = member_from_extension(ext);
    if (!m) throw_data_error(file, pending_.name, "unknown member extension '" + std::string(ext) + "'");
    const std::size_t i = member_index(*m);
    if (have[i]) throw_data_error(file, pending_.name, "duplicate member in sample");
    have[i] = true;
    ++got;
    if (!images && is_image(*m)) {
      out.members[i].clear();
      tar_.skip();
    } else {
      tar_.read(out.members[i]);
    }
    have_pending_ = false;
  }
  if (got == 0) return false;
  for (std::size_t i = 0; i < kMemberCount; ++i)
    if (!have[i])
      throw_data_error(file, out.key + "." + std::string(kMemberExtensions[i]), "sample lacks this member");
  seen_.insert(out.key);
  ++count_;
  return true;
}

}  // namespace dmoe::shards
