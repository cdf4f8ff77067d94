// One frame of a clip with its future ego path, and the HD maps by town.

#include "scene.h"
#include "audit_sections.h"
#include "dmoe/audit/gltf_export.h"
#include "dmoe/audit/pictures.h"
#include "dmoe/core/error.h"
#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/hd_map.h"

namespace dmoe::audit {

namespace fs = std::filesystem;

const BevMap* MapCache::get(const std::string& town, std::string& note) {
  auto it = maps_.find(town);
  if (it == maps_.end()) {
    std::unique_ptr<BevMap> m;
    const fs::path p = dir_ / (town + "_HD_map.npz");
    std::error_code ec;
    if (!dir_.empty() && fs::is_regular_file(p, ec)) {
      try {
        dataset::MapLoadOptions mo;
        mo.marking_points = false;
        m = std::make_unique<BevMap>(dataset::load_hd_map(p, mo));
      } catch (const Error& e) {
        notes_[town] = e.what();
      }
    } else {
      notes_[town] = "no " + p.filename().string() + " in " +
                     (dir_.empty() ? std::string("(no maps folder)") : dir_.string());
    }
    it = maps_.emplace(town, std::move(m)).first;
  }
  note = notes_.count(town) ? notes_[town] : "";
  return it->second.get();
}

FrameScene read_scene(const ClipInfo& ci, std::size_t pos, int future_frames) {
  FrameScene s;
  s.clip = dataset::open_clip(ci.path);
  if (pos >= s.clip.frame_count())
    throw Error(ExitCode::kUsage, ci.name, "frame",
                "frame " + std::to_string(pos) + " is outside the clip's " +
                    std::to_string(s.clip.frame_count()) + " frames");
  dataset::AnnoReader reader;
  s.frame = reader.read(s.clip.anno_files[pos]);
  dataset::AnnoFrame f;
  for (std::size_t k = pos + 1;
       k < s.clip.frame_count() && k <= pos + static_cast<std::size_t>(future_frames); ++k) {
    reader.read_into(s.clip.anno_files[k], f);
    if (!f.boxes.empty()) s.future.push_back(f.ego().location);
  }
  return s;
}

Json section_gltf(const AuditInputs& in, const AuditOptions& o, const std::string& gltf_clip,
                  std::size_t gltf_pos, MapCache& maps) {
  if (gltf_clip.empty()) return nullptr;
  const ClipInfo* ci = in.find(gltf_clip);
  if (!ci || !ci->in_data)
    throw Error(ExitCode::kUsage, "", "--gltf", "clip '" + gltf_clip + "' is not under the data root");
  if (!ci->open_error.empty()) throw Error(ExitCode::kDataErr, ci->path.string(), "--gltf", ci->open_error);
  const FrameScene sc = read_scene(*ci, gltf_pos, in.config.pictures.future_frames);
  std::string note;
  const BevMap* map = maps.get(ci->town, note);
  char buf[16];
  std::snprintf(buf, sizeof buf, "%05zu", gltf_pos);
  const std::string file = "scene_" + gltf_clip + "_" + buf + ".gltf";
  const GltfStats st =
      export_gltf_scene(sc.frame, sc.future, map, in.config.pictures.bev_range_m, o.out / file);
  Json gltf = {{"clip", gltf_clip},
               {"frame", gltf_pos},
               {"files", st.files},
               {"meshes", st.meshes},
               {"nodes", st.nodes},
               {"boxes", st.boxes},
               {"lanes", st.lanes},
               {"future_markers", st.future_markers},
               {"map", map ? Json(ci->town) : Json(nullptr)},
               {"axes", "glTF +Y up: (x, z, y) of CARLA, ego at the origin"}};
  if (!note.empty()) gltf["note"] = note;
  return gltf;
}

}  // namespace dmoe::audit
