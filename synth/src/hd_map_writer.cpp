#include "dmoe/synth/hd_map_writer.h"

#include <libdeflate.h>

#include <memory>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/npy.h"
#include "dmoe/synth/pickle_writer.h"
#include "synth_math.h"

namespace dmoe::synth {
namespace {

void put16(std::string& o, std::uint32_t v) {
  o.push_back(static_cast<char>(v & 0xff));
  o.push_back(static_cast<char>((v >> 8) & 0xff));
}
void put32(std::string& o, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) o.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}

void write_xyz(PickleWriter& pw, double x, double y, double z) {
  pw.begin_tuple();
  pw.float_(x);
  pw.float_(y);
  pw.float_(z);
  pw.end_tuple();
}

void write_key(PickleWriter& pw, const std::optional<LaneKey>& k) {
  pw.begin_tuple();
  if (k) {
    pw.int_(k->road);
    pw.int_(k->lane);
  } else {
    pw.none();
    pw.none();
  }
  pw.end_tuple();
}

void write_topology(PickleWriter& pw, const Town& town, const Lane& l) {
  pw.begin_list();
  for (const LaneKey& s : l.successors) {
    const Lane* sl = town.find_lane(s);
    if (!sl || sl->type != LaneType::kDriving) continue;  // §4: driving lanes only
    pw.begin_tuple();
    pw.int_(s.road);
    pw.int_(s.lane);
    pw.end_tuple();
  }
  pw.end_list();
}

void write_marking(PickleWriter& pw, const Town& town, const Lane& l, double side, MarkingType type,
                   MarkingColor color) {
  pw.begin_dict();
  pw.str("Points");
  pw.begin_list();
  const double half = side * l.width / 2.0;
  for (std::size_t i = 0; i < l.pts.size(); ++i) {
    const Vec2 q = l.pts[i] + half * right_vec(l.yaw[i]);
    pw.begin_tuple();
    write_xyz(pw, q.x(), q.y(), 0.0);
    write_xyz(pw, 0.0, 0.0, wrap_deg(l.yaw[i] * kDegPerRad));  // (roll, pitch, yaw), §4
    pw.end_tuple();
  }
  pw.end_list();
  pw.str("Type");
  pw.str(marking_type_name(type));
  pw.str("Color");
  pw.str(marking_color_name(color));
  pw.str("Topology");
  write_topology(pw, town, l);
  pw.end_dict();
}

void write_center(PickleWriter& pw, const Town& town, const Lane& l) {
  pw.begin_dict();
  pw.str("Points");
  pw.begin_list();
  for (std::size_t i = 0; i < l.pts.size(); ++i) {
    pw.begin_tuple();
    write_xyz(pw, l.pts[i].x(), l.pts[i].y(), 0.0);
    write_xyz(pw, 0.0, 0.0, wrap_deg(l.yaw[i] * kDegPerRad));
    pw.bool_(l.in_junction);
    pw.end_tuple();
  }
  pw.end_list();
  pw.str("Type");
  pw.str("Center");
  pw.str("Color");
  pw.str("White");
  pw.str("Topology");
  write_topology(pw, town, l);
  // Every point of a lane shares its junction flag: no changes along the segment (§4).
  pw.str("TopologyType");
  pw.str(l.in_junction ? "Junction" : "Normal");
  pw.str("Left");
  write_key(pw, l.left);
  pw.str("Right");
  write_key(pw, l.right);
  pw.end_dict();
}

}  // namespace

std::string pickle_hd_map(const Town& town) {
  PickleWriter pw;
  std::size_t points = 0;
  for (const Lane& l : town.lanes) points += l.pts.size();
  pw.reserve(points * 3 * 76 + (1 << 20));  // ~76 bytes per pickled point, 3 segments per lane
  std::size_t rows = 0;
  for (const Road& r : town.roads) {
    bool any = false;
    for (int id : r.lane_ids) {
      const Lane* l = town.find_lane({r.id, id});
      if (l && l->type == LaneType::kDriving) any = true;
    }
    if (any) ++rows;
  }
  pw.begin_object_array(rows, 2);
  for (const Road& r : town.roads) {
    std::vector<const Lane*> lanes;
    for (int id : r.lane_ids) {
      const Lane* l = town.find_lane({r.id, id});
      if (l && l->type == LaneType::kDriving) lanes.push_back(l);
    }
    if (lanes.empty()) continue;
    pw.int_(r.id);
    pw.begin_dict();
    for (const Lane* l : lanes) {
      pw.int_(l->key.lane);
      pw.begin_list();
      write_marking(pw, town, *l, -1.0, l->left_marking, l->left_color);
      write_marking(pw, town, *l, +1.0, l->right_marking, l->right_color);
      write_center(pw, town, *l);
      pw.end_list();
    }
    bool has_tv = false;
    for (const auto& tv : town.trigger_volumes) has_tv |= tv.road_id == r.id;
    if (has_tv) {
      pw.str("Trigger_Volumes");
      pw.begin_list();
      for (const auto& tv : town.trigger_volumes) {
        if (tv.road_id != r.id) continue;
        pw.begin_dict();
        pw.str("Points");
        pw.begin_list();
        for (const Vec3& q : tv.points) {
          pw.begin_list();
          pw.float_(q.x());
          pw.float_(q.y());
          pw.float_(q.z());
          pw.end_list();
        }
        pw.end_list();
        pw.str("Type");
        pw.str(tv.type);
        pw.str("ParentActor_Location");
        pw.begin_list();
        pw.float_(tv.parent_location.x());
        pw.float_(tv.parent_location.y());
        pw.float_(tv.parent_location.z());
        pw.end_list();
        pw.end_dict();
      }
      pw.end_list();
    }
    pw.end_dict();
  }
  pw.end_object_array();
  return pw.finish();
}

std::string npy_object_array(std::string_view pickle, std::size_t rows, std::size_t cols) {
  const std::size_t shape[2] = {rows, cols};
  std::string out = dataset::npy_header("|O", shape);
  out.append(pickle);
  return out;
}

std::string zip_single(std::string_view member_name, std::string_view data, int level) {
  if (data.size() >= 0xffffffffULL)
    throw Error(ExitCode::kSoftware, std::string(member_name), "", "zip member above 4 GiB");
  struct Del {
    void operator()(libdeflate_compressor* c) const { libdeflate_free_compressor(c); }
  };
  std::unique_ptr<libdeflate_compressor, Del> comp(libdeflate_alloc_compressor(level));
  if (!comp)
    throw Error(ExitCode::kSoftware, std::string(member_name), "", "libdeflate_alloc_compressor failed");
  std::string deflated(libdeflate_deflate_compress_bound(comp.get(), data.size()), '\0');
  const std::size_t csize =
      libdeflate_deflate_compress(comp.get(), data.data(), data.size(), deflated.data(), deflated.size());
  if (csize == 0) throw Error(ExitCode::kSoftware, std::string(member_name), "", "deflate failed");
  deflated.resize(csize);
  const std::uint32_t crc = libdeflate_crc32(0, data.data(), data.size());
  constexpr std::uint32_t kTime = 0, kDate = (0 << 9) | (1 << 5) | 1;  // 1980-01-01 00:00:00
  std::string out;
  out.reserve(csize + 200);
  // Local file header.
  put32(out, 0x04034b50);
  put16(out, 20);  // version needed: 2.0 (deflate)
  put16(out, 0);   // flags
  put16(out, 8);   // deflate
  put16(out, kTime);
  put16(out, kDate);
  put32(out, crc);
  put32(out, static_cast<std::uint32_t>(csize));
  put32(out, static_cast<std::uint32_t>(data.size()));
  put16(out, static_cast<std::uint32_t>(member_name.size()));
  put16(out, 0);
  out.append(member_name);
  out += deflated;
  const std::uint32_t cd_offset = static_cast<std::uint32_t>(out.size());
  // Central directory.
  put32(out, 0x02014b50);
  put16(out, (3 << 8) | 20);  // made by: UNIX, 2.0
  put16(out, 20);
  put16(out, 0);
  put16(out, 8);
  put16(out, kTime);
  put16(out, kDate);
  put32(out, crc);
  put32(out, static_cast<std::uint32_t>(csize));
  put32(out, static_cast<std::uint32_t>(data.size()));
  put16(out, static_cast<std::uint32_t>(member_name.size()));
  put16(out, 0);               // extra
  put16(out, 0);               // comment
  put16(out, 0);               // disk
  put16(out, 0);               // internal attributes
  put32(out, 0100644u << 16);  // external: regular file rw-r--r--
  put32(out, 0);               // local header offset
  out.append(member_name);
  const std::uint32_t cd_size = static_cast<std::uint32_t>(out.size()) - cd_offset;
  // End of central directory.
  put32(out, 0x06054b50);
  put16(out, 0);
  put16(out, 0);
  put16(out, 1);
  put16(out, 1);
  put32(out, cd_size);
  put32(out, cd_offset);
  put16(out, 0);
  return out;
}

std::string encode_hd_map_npz(const Town& town, int level) {
  const std::string pickle = pickle_hd_map(town);
  std::size_t rows = 0;
  for (const Road& r : town.roads)
    for (int id : r.lane_ids) {
      const Lane* l = town.find_lane({r.id, id});
      if (l && l->type == LaneType::kDriving) {
        ++rows;
        break;
      }
    }
  return zip_single("arr.npy", npy_object_array(pickle, rows, 2), level);
}

std::filesystem::path write_hd_map(const Town& town, const std::filesystem::path& dir, int level) {
  const auto path = dir / (town.name + "_HD_map.npz");
  write_file_atomic(path, encode_hd_map_npz(town, level));
  return path;
}

}  // namespace dmoe::synth
