// audit.json "samples": the frames worth a picture, drawn (BEV PNG, camera contact sheet JPEG).

#include <algorithm>
#include <set>

#include "audit_sections.h"
#include "dmoe/audit/label_set.h"
#include "dmoe/audit/label_stats.h"
#include "dmoe/audit/pictures.h"
#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/stable_hash.h"
#include "dmoe/image/jpeg_codec.h"
#include "dmoe/image/png.h"
#include "scene.h"

namespace dmoe::audit {

namespace {

struct Sample {
  Candidate cand;
  std::string id;
  std::vector<ViewMark> marks;
};

std::vector<Sample> choose_samples(const AuditInputs& in, std::vector<Candidate> cands, std::uint64_t seed) {
  const std::size_t cap = static_cast<std::size_t>(in.config.pictures.max_samples);
  // Only frames of clips whose data is there.
  std::erase_if(cands, [&](const Candidate& c) {
    const ClipInfo* ci = in.find(c.clip);
    return !ci || !ci->in_data || !ci->open_error.empty() || c.pos >= ci->frames;
  });
  const std::vector<std::string> kinds = {"disagree_against", "disagree_truth", "isolated_segment"};
  std::vector<std::vector<std::size_t>> per(kinds.size());
  for (std::size_t i = 0; i < cands.size(); ++i)
    for (std::size_t k = 0; k < kinds.size(); ++k)
      if (cands[i].kind == kinds[k]) per[k].push_back(i);
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    std::uint64_t s = seed ^ (0x243F6A8885A308D3ull * (k + 1));
    seeded_shuffle(per[k], splitmix64(s));
    // Spread over clips: the first (shuffled) candidate of every clip first, then the rest.
    std::set<std::string> seen;
    std::vector<std::size_t> first, rest;
    for (std::size_t i : per[k]) (seen.insert(cands[i].clip).second ? first : rest).push_back(i);
    first.insert(first.end(), rest.begin(), rest.end());
    per[k] = std::move(first);
  }
  std::vector<std::size_t> chosen;
  std::set<std::pair<std::string, std::size_t>> taken;
  for (std::size_t round = 0; chosen.size() < cap; ++round) {
    bool any = false;
    for (std::size_t k = 0; k < kinds.size() && chosen.size() < cap; ++k) {
      if (round >= per[k].size()) continue;
      any = true;
      const Candidate& c = cands[per[k][round]];
      if (taken.insert({c.clip, c.pos}).second) chosen.push_back(per[k][round]);
    }
    if (!any) break;
  }
  std::sort(chosen.begin(), chosen.end(), [&](std::size_t a, std::size_t b) {
    if (cands[a].clip != cands[b].clip) return cands[a].clip < cands[b].clip;
    return cands[a].pos < cands[b].pos;
  });
  std::vector<Sample> out;
  for (std::size_t i : chosen) {
    Sample s{cands[i], "", {}};
    char buf[16];
    std::snprintf(buf, sizeof buf, "%05zu", s.cand.pos);
    s.id = s.cand.clip + "_" + buf;
    const HeadFile* f = in.labels.find("camera", s.cand.clip);
    const HeadSpec& h = *find_head("camera");
    if (f && s.cand.pos < f->codes.size()) s.marks.push_back({"labels", code_name(h, f->codes[s.cand.pos])});
    if (in.against)
      if (const HeadFile* a = in.against->find("camera", s.cand.clip); a && s.cand.pos < a->codes.size())
        s.marks.push_back({"against", code_name(h, a->codes[s.cand.pos])});
    const ClipInfo* ci = in.find(s.cand.clip);
    if (ci && ci->truth && s.cand.pos < ci->truth->frames.size() && ci->truth->frames[s.cand.pos].present)
      s.marks.push_back({"truth", ci->truth->frames[s.cand.pos].camera_name});
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

Pictures section_samples(const AuditInputs& in, const AuditOptions& o,
                         const std::vector<Candidate>& candidates, MapCache& maps) {
  Pictures p;
  if (!o.pictures || in.config.pictures.max_samples <= 0) return p;
  const std::vector<Sample> chosen = choose_samples(in, candidates, o.seed);
  if (!chosen.empty()) ensure_dir(o.out / "samples");
  BevOptions bo;
  bo.range_m = in.config.pictures.bev_range_m;
  bo.pixels = in.config.pictures.bev_pixels;
  for (const Sample& s : chosen) {
    const ClipInfo& ci = *in.find(s.cand.clip);
    Json sj = {{"id", s.id},
               {"kind", s.cand.kind},
               {"clip", s.cand.clip},
               {"frame", s.cand.pos},
               {"what", s.cand.what}};
    Json marks = Json::object();
    for (const ViewMark& m : s.marks) marks[m.source] = m.camera;
    sj["labels"] = marks;
    try {
      const FrameScene sc = read_scene(ci, s.cand.pos, in.config.pictures.future_frames);
      std::string note;
      const BevMap* map = maps.get(ci.town, note);
      std::string caption = s.cand.clip + " frame " + std::to_string(s.cand.pos);
      const cv::Mat bev = draw_bev(sc.frame, sc.future, map, s.marks, bo, caption);
      const cv::Mat cams =
          contact_sheet(sc.clip, sc.clip.frames[s.cand.pos], s.marks, in.config.pictures.tile_width, caption);
      image::JpegCodec jpeg;
      SampleImages si{s.id, image::encode_png(bev), jpeg.encode(cams, {image::PixelOrder::kBgr, 85, false})};
      write_file_atomic(o.out / "samples" / (s.id + "_bev.png"), si.bev);
      write_file_atomic(o.out / "samples" / (s.id + "_cams.jpg"), si.cams);
      sj["bev"] = "samples/" + s.id + "_bev.png";
      sj["cams"] = "samples/" + s.id + "_cams.jpg";
      sj["map"] = map ? Json(ci.town) : Json(nullptr);
      if (!note.empty()) sj["note"] = note;
      p.images.push_back(std::move(si));
    } catch (const Error& e) {
      sj["error"] = e.what();
    }
    p.frames.push_back(sj);
  }
  return p;
}

}  // namespace dmoe::audit
