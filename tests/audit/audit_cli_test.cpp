// `dmoe audit` end to end on a synthetic world: the figures of audit.json
// against counts computed here from the label files, planted errors caught
// with the right clips listed, a threshold breach giving exit code 3, the
// HTML rendered by headless Chromium, the glTF export.
#include <assimp/scene.h>
#include <gtest/gtest.h>
#include <assimp/Importer.hpp>

#include <cmath>
#include <cstdlib>
#include <opencv2/core.hpp>
#include <set>

#include "audit_world.h"
#include "dmoe/image/image_file.h"

namespace {

using namespace dmoe::audit_test;
using dmoe::test::run_command;
using dmoe::test::run_dmoe;

const std::vector<std::string> kCameraClasses = {"NULL",     "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT",
                                                 "CAM_BACK", "CAM_BACK_LEFT",  "CAM_BACK_RIGHT"};

struct Independent {
  std::map<std::string, std::uint64_t> counts;
  std::uint64_t frames = 0, flips = 0, isolated = 0;
};

Independent count_head(const fs::path& folder, const std::vector<std::string>& clips) {
  Independent r;
  for (const std::string& c : clips) {
    const std::vector<std::string> v = read_labels(folder / (c + ".json"));
    r.frames += v.size();
    for (const std::string& l : v) ++r.counts[l];
    // Runs.
    std::vector<std::size_t> lens;
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i == 0 || v[i] != v[i - 1])
        lens.push_back(1);
      else
        ++lens.back();
    }
    r.flips += lens.empty() ? 0 : lens.size() - 1;
    for (std::size_t s = 1; s + 1 < lens.size(); ++s) r.isolated += lens[s] <= 2 ? 1 : 0;
  }
  return r;
}

// Cohen's kappa from two label sequences, computed from scratch.
double kappa(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  std::map<std::string, double> pa, pb;
  double agree = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    pa[a[i]] += 1;
    pb[b[i]] += 1;
    agree += a[i] == b[i] ? 1 : 0;
  }
  const double n = static_cast<double>(a.size());
  double pe = 0;
  for (const auto& [k, v] : pa) pe += (v / n) * (pb.count(k) ? pb[k] / n : 0.0);
  return (agree / n - pe) / (1 - pe);
}

std::string audit_cmd(const std::string& extra, const fs::path& out) {
  const World& w = world();
  return "audit " + w.labels.string() + " --data " + w.data.string() + " --out " + out.string() +
         " --compact " + extra;
}

TEST(AuditCli, FiguresMatchCountsComputedFromTheLabelFiles) {
  const World& w = world();
  ASSERT_EQ(w.clips.size(), 6u);
  dmoe::test::TempDir tmp;
  // One clip in "val", the rest unlisted.
  const fs::path split = tmp / "split.json";
  dmoe::write_file_atomic(split, "{\"val\": [\"v1/" + w.clips[0] + "\"]}");
  const auto r = run_dmoe(audit_cmd("--truth --splits " + split.string() + " --seed 3", tmp / "r1"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const Json s = Json::parse(r.out);
  EXPECT_EQ(s["exit_code"], 0);
  EXPECT_EQ(s["clips"], 6);
  const Json a = read_json(tmp / "r1/audit.json");
  EXPECT_EQ(a["format"], "dmoe-audit");
  EXPECT_EQ(a["version"], 1);
  EXPECT_TRUE(a["checks"]["passed"].get<bool>()) << a["checks"].dump(1);

  // Provenance.
  const Json manifest = read_json(w.labels / "manifest.json");
  EXPECT_EQ(a["provenance"]["labels"]["rules_config"]["hash"], manifest["config"]["hash"]);
  EXPECT_EQ(a["provenance"]["labels"]["manifest_sha256"].get<std::string>().size(), 64u);
  EXPECT_EQ(a["provenance"]["audit_config"]["source"], "built-in");

  // Integrity.
  const Json& in = a["integrity"];
  EXPECT_EQ(in["clips_scanned"], 6);
  EXPECT_EQ(in["clips_labelled"], 6);
  EXPECT_EQ(in["length_mismatch_count"], 0);
  EXPECT_EQ(in["errors"], 0);

  // Balance and temporal figures, per head, against counts made here.
  for (const auto& [head, folder] : std::vector<std::pair<std::string, std::string>>{
           {"camera", "camera_labels"}, {"drivemoe7", "scenario_labels"}}) {
    const Independent ind = count_head(w.labels / folder, w.clips);
    const Json& all = a["balance"]["heads"][head]["by_split"]["all"];
    EXPECT_EQ(all["frames"].get<std::uint64_t>(), ind.frames) << head;
    std::uint64_t k = 0;
    for (const auto& [cls, n] : all["counts"].items()) {
      const std::uint64_t want = ind.counts.count(cls) ? ind.counts.at(cls) : 0;
      EXPECT_EQ(n.get<std::uint64_t>(), want) << head << " " << cls;
      k += want > 0 ? 1 : 0;
    }
    for (const auto& [cls, n] : ind.counts) {
      ASSERT_TRUE(all["counts"].contains(cls)) << cls;
      // sklearn "balanced" weights.
      EXPECT_NEAR(all["class_weights"][cls].get<double>(),
                  static_cast<double>(ind.frames) / (static_cast<double>(k) * static_cast<double>(n)), 1e-5);
    }
    const Json& t = a["temporal"]["heads"][head];
    EXPECT_EQ(t["flips"].get<std::uint64_t>(), ind.flips) << head;
    EXPECT_EQ(t["isolated_segments"].get<std::uint64_t>(), ind.isolated) << head;
    EXPECT_NEAR(t["flip_rate"].get<double>(),
                static_cast<double>(ind.flips) / static_cast<double>(ind.frames - w.clips.size()), 1e-6);
  }
  // Splits: "val" holds exactly clip 0.
  EXPECT_EQ(a["balance"]["splits"], Json::parse("[\"all\", \"val\", \"unlisted\"]"));
  const auto c0 = read_labels(w.labels / "camera_labels" / (w.clips[0] + ".json"));
  EXPECT_EQ(a["balance"]["heads"]["camera"]["by_split"]["val"]["frames"].get<std::size_t>(), c0.size());
  EXPECT_EQ(a["balance"]["heads"]["camera"]["by_split"]["val"]["clips"], 1);

  // Breakdowns: one clip per scenario type here.
  const Json& bt = a["breakdowns"]["camera"]["scenario_type"];
  EXPECT_EQ(bt.size(), 6u);
  for (const auto& [type, row] : bt.items()) EXPECT_EQ(row["clips"], 1) << type;

  // Rules: every frame either fell to the default or was decided by one rule.
  std::uint64_t none = 0, frames = 0;
  for (const std::string& c : w.clips) {
    const std::string text = dmoe::read_file(w.labels / "provenance" / (c + ".jsonl"));
    std::size_t pos = text.find('\n') + 1;  // skip the header
    while (pos < text.size()) {
      const std::size_t end = text.find('\n', pos);
      const Json line = Json::parse(text.substr(pos, end - pos));
      ++frames;
      none += line["rule"] == "none" ? 1 : 0;
      pos = end == std::string::npos ? text.size() : end + 1;
    }
  }
  const Json& rules = a["rules"];
  ASSERT_TRUE(rules["available"].get<bool>());
  EXPECT_EQ(rules["frames"].get<std::uint64_t>(), frames);
  EXPECT_EQ(rules["dataset"]["default_frames"].get<std::uint64_t>(), none);
  std::uint64_t won = 0;
  for (const Json& t : rules["table"]) won += t["won"].get<std::uint64_t>();
  EXPECT_EQ(won + none, frames);

  // Truth agreement on every frame whose sidecar names a critical view, recomputed from the sidecars.
  std::uint64_t tf = 0, ta = 0;
  for (const std::string& c : w.clips) {
    const auto cam = read_labels(w.labels / "camera_labels" / (c + ".json"));
    const Json t = read_json(w.data / c / "synth_truth.json");
    for (const Json& e : t["labels"]) {
      // Only frames whose sidecar names a view count (truth.side_views_only, as
      // tests/annotate/synth_agreement_test.cpp does).
      const std::string want = e["critical_camera"];
      if (want == "NULL" || want == "CAM_FRONT") continue;
      ++tf;
      ta += cam.at(e["frame"].get<std::size_t>()) == want ? 1 : 0;
    }
  }
  const Json& tc = a["agreement"]["truth"]["heads"]["camera"]["compared"];
  EXPECT_GT(tf, 50u);
  EXPECT_EQ(tc["frames"].get<std::uint64_t>(), tf);
  EXPECT_EQ(tc["agree"].get<std::uint64_t>(), ta);
  EXPECT_NEAR(tc["raw_agreement"].get<double>(), static_cast<double>(ta) / static_cast<double>(tf), 1e-6);

  // Deterministic: a second run gives the same audit.json byte for byte.
  const auto r2 = run_dmoe(audit_cmd("--truth --splits " + split.string() + " --seed 3", tmp / "r2"));
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_EQ(dmoe::read_file(tmp / "r1/audit.json"), dmoe::read_file(tmp / "r2/audit.json"));
  EXPECT_EQ(dmoe::read_file(tmp / "r1/index.html"), dmoe::read_file(tmp / "r2/index.html"));
  EXPECT_TRUE(fs::exists(tmp / "r1/audit.md"));
}

// Copies LABELS, shifts a camera segment in one clip and swaps a class in another.
struct Planted {
  std::string shifted, swapped;
  std::size_t shifted_first = 0, shifted_disagree = 0, swapped_disagree = 0;
};

Planted plant_errors(const fs::path& copy) {
  const World& w = world();
  fs::copy(w.labels, copy, fs::copy_options::recursive);
  Planted p;
  for (const std::string& c : w.clips) {
    const fs::path f = copy / "camera_labels" / (c + ".json");
    std::vector<std::string> v = read_labels(f);
    if (p.shifted.empty()) {
      // A non-NULL run starting after frame 0 and ending at least 5 frames before the end, >= 6 frames long.
      for (std::size_t i = 1; i < v.size(); ++i) {
        if (v[i] == "NULL" || v[i] == v[i - 1]) continue;
        std::size_t j = i;
        while (j + 1 < v.size() && v[j + 1] == v[i]) ++j;
        bool same_after = j + 5 < v.size();
        for (std::size_t k = j + 1; same_after && k <= j + 4; ++k) same_after = v[k] == v[i - 1];
        if (j - i + 1 >= 6 && same_after) {
          const std::string seg = v[i], before = v[i - 1];
          for (std::size_t k = i; k < i + 4; ++k) v[k] = before;
          for (std::size_t k = j + 1; k <= j + 4; ++k) v[k] = seg;
          p.shifted = c;
          p.shifted_first = i;
          p.shifted_disagree = 8;
          write_labels(f, v);
          break;
        }
        i = j;
      }
      if (p.shifted == c) continue;
    }
    if (p.swapped.empty()) {
      std::map<std::string, std::size_t> n;
      for (const std::string& l : v)
        if (l != "NULL") ++n[l];
      if (n.empty()) continue;
      const std::string from = n.begin()->first;
      const std::string to = from == "CAM_BACK_RIGHT" ? "CAM_BACK_LEFT" : "CAM_BACK_RIGHT";
      for (std::string& l : v)
        if (l == from) l = to;
      p.swapped = c;
      p.swapped_disagree = n.begin()->second;
      write_labels(f, v);
    }
  }
  return p;
}

TEST(AuditCli, PlantedErrorsAreCaughtWithTheRightClipsListed) {
  const World& w = world();
  dmoe::test::TempDir tmp;
  const Planted p = plant_errors(tmp / "planted");
  ASSERT_FALSE(p.shifted.empty());
  ASSERT_FALSE(p.swapped.empty());
  ASSERT_NE(p.shifted, p.swapped);
  const auto r = run_dmoe(audit_cmd("--against " + (tmp / "planted").string(), tmp / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const Json a = read_json(tmp / "r/audit.json");
  const Json& cam = a["agreement"]["against"]["heads"]["camera"];
  EXPECT_EQ(cam["clips_compared"], 6);
  EXPECT_EQ(cam["clips_changed"], 2);
  std::map<std::string, Json> worst;
  for (const Json& c : cam["worst_clips"]) worst[c["clip"].get<std::string>()] = c;
  ASSERT_EQ(worst.size(), 2u) << cam["worst_clips"].dump(1);
  ASSERT_TRUE(worst.count(p.shifted));
  ASSERT_TRUE(worst.count(p.swapped));
  EXPECT_EQ(worst[p.shifted]["disagree"].get<std::size_t>(), p.shifted_disagree);
  EXPECT_EQ(worst[p.shifted]["first_disagreements"][0].get<std::size_t>(), p.shifted_first);
  EXPECT_EQ(worst[p.swapped]["disagree"].get<std::size_t>(), p.swapped_disagree);

  // Raw agreement and kappa, recomputed here over all frames.
  std::vector<std::string> ours, theirs;
  for (const std::string& c : w.clips) {
    const auto x = read_labels(w.labels / "camera_labels" / (c + ".json"));
    const auto y = read_labels(tmp / "planted/camera_labels" / (c + ".json"));
    ours.insert(ours.end(), x.begin(), x.end());
    theirs.insert(theirs.end(), y.begin(), y.end());
  }
  const double n = static_cast<double>(ours.size());
  EXPECT_EQ(cam["frames"].get<std::size_t>(), ours.size());
  EXPECT_NEAR(cam["raw_agreement"].get<double>(),
              (n - static_cast<double>(p.shifted_disagree + p.swapped_disagree)) / n, 1e-6);
  EXPECT_NEAR(cam["kappa"].get<double>(), kappa(ours, theirs), 1e-5);
  // The other heads were not touched.
  EXPECT_DOUBLE_EQ(a["agreement"]["against"]["heads"]["drivemoe7"]["raw_agreement"].get<double>(), 1.0);
  EXPECT_TRUE(a["agreement"]["against"]["heads"]["drivemoe7"]["worst_clips"].empty());

  // Pictures of disagreeing frames: only the two planted clips, files in the report.
  std::size_t disagree_samples = 0;
  for (const Json& s : a["samples"]["frames"]) {
    ASSERT_TRUE(s.contains("bev")) << s.dump();
    EXPECT_TRUE(fs::exists(tmp / "r" / s["bev"].get<std::string>()));
    EXPECT_TRUE(fs::exists(tmp / "r" / s["cams"].get<std::string>()));
    if (s["kind"] != "disagree_against") continue;
    ++disagree_samples;
    EXPECT_TRUE(s["clip"] == p.shifted || s["clip"] == p.swapped) << s.dump();
    EXPECT_TRUE(s["labels"].contains("against"));
  }
  EXPECT_GE(disagree_samples, 2u);
  const cv::Mat bev =
      dmoe::image::read_image(tmp / "r" / a["samples"]["frames"][0]["bev"].get<std::string>());
  ASSERT_FALSE(bev.empty());
  cv::Scalar mean, sd;
  cv::meanStdDev(bev, mean, sd);
  EXPECT_GT(sd[0] + sd[1] + sd[2], 10.0);  // a drawing, not a blank image
}

TEST(AuditCli, ThresholdBreachGivesExitCode3) {
  const World& w = world();
  dmoe::test::TempDir tmp;
  const Planted p = plant_errors(tmp / "planted");
  const fs::path cfg = tmp / "strict.yaml";
  dmoe::write_file_atomic(
      cfg, "schema_version: 1\nthresholds:\n  min_agreement_against: 0.9999\n  max_flip_rate: 0.0\n");
  const auto r = run_dmoe(audit_cmd(
      "--no-pictures --against " + (tmp / "planted").string() + " --config " + cfg.string(), tmp / "r"));
  ASSERT_EQ(r.exit_code, 3) << r.out << r.err;
  const Json s = Json::parse(r.out);
  EXPECT_EQ(s["exit_code"], 3);
  const std::set<std::string> failed(s["checks"]["failed"].begin(), s["checks"]["failed"].end());
  EXPECT_TRUE(failed.count("min_agreement_against[camera]")) << r.out;
  EXPECT_TRUE(failed.count("max_flip_rate[camera]")) << r.out;
  EXPECT_FALSE(failed.count("min_agreement_against[drivemoe7]")) << r.out;  // untouched: agreement 1
  const Json a = read_json(tmp / "r/audit.json");
  EXPECT_FALSE(a["checks"]["passed"].get<bool>());
  EXPECT_EQ(std::set<std::string>(a["checks"]["failed"].begin(), a["checks"]["failed"].end()), failed);
  EXPECT_NE(r.err.find("threshold check(s) failed"), std::string::npos) << r.err;
  EXPECT_EQ(a["provenance"]["audit_config"]["source"], cfg.string());

  // An unknown key in the config: exit 78 naming the file and the key.
  dmoe::write_file_atomic(cfg, "thresholds:\n  max_flip_rat: 0.1\n");
  const auto bad = run_dmoe(audit_cmd("--config " + cfg.string(), tmp / "r2"));
  EXPECT_EQ(bad.exit_code, 78) << bad.err;
  EXPECT_NE(bad.err.find(cfg.string()), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("thresholds.max_flip_rat"), std::string::npos) << bad.err;
  (void)w;
}

TEST(AuditCli, BadInputsGiveSysexitsCodes) {
  dmoe::test::TempDir tmp;
  const auto missing = run_dmoe("audit " + (tmp / "nope").string() + " --data " + tmp.path().string() +
                                " --out " + (tmp / "r").string());
  EXPECT_EQ(missing.exit_code, 66) << missing.err;
  EXPECT_NE(missing.err.find("nope"), std::string::npos) << missing.err;
  const auto usage = run_dmoe("audit " + tmp.path().string() + " --out " + (tmp / "r").string());
  EXPECT_EQ(usage.exit_code, 64) << usage.err;
  EXPECT_NE(usage.err.find("--data"), std::string::npos) << usage.err;
  const auto help = run_dmoe("audit --help");
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.out.find("Examples:"), std::string::npos);
  EXPECT_NE(help.out.find("--against"), std::string::npos);
}

fs::path find_chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return {};
}

TEST(AuditCli, HtmlOpensInHeadlessChromiumAndShowsTheCharts) {
  dmoe::test::TempDir tmp;
  const auto r = run_dmoe(audit_cmd("--truth", tmp / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string html = dmoe::read_file(tmp / "r/index.html");
  // Self-contained: inline SVG charts, pictures as data: URIs, nothing fetched.
  EXPECT_GE(std::count(html.begin(), html.end(), '\n'), 1);
  std::size_t svgs = 0;
  for (std::size_t p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  EXPECT_GE(svgs, 6u);
  EXPECT_EQ(html.find("src=\"http"), std::string::npos);
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<link"), std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64,"), std::string::npos);

  const fs::path chromium = find_chromium();
  if (chromium.empty())
    GTEST_SKIP() << "chromium not found (scripts/test.sh installs Debian's chromium when missing): "
                    "the screenshot check did not run";
  const fs::path shot = tmp / "shot.png";
  const std::string cmd = "timeout 120 " + chromium.string() +
                          " --headless --no-sandbox --disable-gpu --hide-scrollbars --no-first-run"
                          " --user-data-dir=" +
                          (tmp / "profile").string() + " --screenshot=" + shot.string() +
                          " --window-size=1280,2400 file://" + fs::absolute(tmp / "r/index.html").string();
  const auto c = run_command(cmd);
  ASSERT_TRUE(fs::exists(shot)) << "exit " << c.exit_code << "\n" << c.err;
  const cv::Mat img = dmoe::image::read_image(shot);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 1280);
  // Not blank: many distinct colours, and the charts' bar colour (#4e79a7, first palette entry) is on screen.
  std::set<int> colours;
  std::size_t bar_pixels = 0, dark = 0;
  for (int y = 0; y < img.rows; y += 2)
    for (int x = 0; x < img.cols; x += 2) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      colours.insert((p[0] >> 3) << 10 | (p[1] >> 3) << 5 | (p[2] >> 3));
      if (std::abs(p[0] - 167) < 12 && std::abs(p[1] - 121) < 12 && std::abs(p[2] - 78) < 12) ++bar_pixels;
      if (p[0] + p[1] + p[2] < 300) ++dark;
    }
  EXPECT_GT(colours.size(), 50u);
  EXPECT_GT(bar_pixels, 200u) << "no chart bars in the screenshot";
  EXPECT_GT(dark, 1000u) << "no text in the screenshot";
}

TEST(AuditCli, GltfExportIsValidGltf2) {
  const World& w = world();
  dmoe::test::TempDir tmp;
  const std::string clip = w.clips[0];
  const auto r = run_dmoe(audit_cmd("--no-pictures --gltf " + clip + ":40", tmp / "r"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json a = read_json(tmp / "r/audit.json");
  const Json& g = a["gltf"];
  ASSERT_FALSE(g.is_null());
  const fs::path file = tmp / "r" / g["files"][0].get<std::string>();
  ASSERT_EQ(file.extension(), ".gltf");
  const Json doc = read_json(file);
  EXPECT_EQ(doc["asset"]["version"], "2.0");
  EXPECT_EQ(doc["meshes"].size(), g["meshes"].get<std::size_t>());
  EXPECT_EQ(doc["nodes"].size(), g["nodes"].get<std::size_t>());
  EXPECT_GT(g["boxes"].get<std::size_t>(), 1u);  // the ego and more
  EXPECT_GT(g["lanes"].get<std::size_t>(), 0u);  // the mini world ships HD maps
  // Boxes in the frame within range = cuboids.
  for (const Json& b : doc["buffers"]) {
    const fs::path bin = tmp / "r" / b["uri"].get<std::string>();
    ASSERT_TRUE(fs::exists(bin)) << bin;
    EXPECT_EQ(fs::file_size(bin), b["byteLength"].get<std::uintmax_t>());
  }
  // Re-import with assimp.
  Assimp::Importer imp;
  const aiScene* s = imp.ReadFile(file.string(), 0);
  ASSERT_NE(s, nullptr) << imp.GetErrorString();
  EXPECT_EQ(s->mNumMeshes, g["meshes"].get<unsigned>());
  EXPECT_GE(s->mNumMaterials, 2u);  // the exporter keeps the materials in use (ego, vehicles, lanes, ...)
  bool ego = false;
  for (const Json& n : doc["nodes"]) ego = ego || n.value("name", "").rfind("ego_vehicle_", 0) == 0;
  EXPECT_TRUE(ego) << "no ego node";
  unsigned tris = 0;
  for (unsigned i = 0; i < s->mNumMeshes; ++i) tris += s->mMeshes[i]->mNumFaces;
  EXPECT_GE(tris, 12u * g["boxes"].get<unsigned>());
}

}  // namespace

namespace {

TEST(AuditCli, IntegrityFindingsAreListedAndGateTheExitCode) {
  const World& w = world();
  dmoe::test::TempDir tmp;
  const fs::path copy = tmp / "labels";
  fs::copy(w.labels, copy, fs::copy_options::recursive);
  // A camera file 10 frames short, an unreadable drivemoe6 file, a missing scenario_labels file,
  // and a clip the manifest lists as skipped (with no labels at all).
  const std::string a = w.clips[1], b = w.clips[2], c = w.clips[3], d = w.clips[4];
  std::vector<std::string> v = read_labels(copy / "camera_labels" / (a + ".json"));
  v.resize(v.size() - 10);
  write_labels(copy / "camera_labels" / (a + ".json"), v);
  dmoe::write_file_atomic(copy / "skill_labels/drivemoe6" / (b + ".json"), "{\"0\": ");
  fs::remove(copy / "scenario_labels" / (c + ".json"));
  for (const fs::path& dir :
       {copy / "camera_labels", copy / "scenario_labels", copy / "skill_labels/b2d5",
        copy / "skill_labels/drivemoe6", copy / "skill_labels/scenario13", copy / "skill_labels/scenario44"})
    fs::remove(dir / (d + ".json"));
  fs::remove(copy / "provenance" / (d + ".jsonl"));
  Json m = read_json(copy / "manifest.json");
  m["skipped"].push_back({{"clip", d}, {"reason", "frame gaps: 3 missing"}});
  dmoe::write_file_atomic(copy / "manifest.json", m.dump(2));

  const auto r = run_dmoe("audit " + copy.string() + " --data " + w.data.string() + " --out " +
                          (tmp / "r").string() + " --compact --no-pictures");
  ASSERT_EQ(r.exit_code, 3) << r.out << r.err;
  const Json au = read_json(tmp / "r/audit.json");
  const Json& in = au["integrity"];
  EXPECT_EQ(in["clips_scanned"], 6);
  EXPECT_EQ(in["clips_labelled"], 5);
  ASSERT_EQ(in["clips_skipped"].size(), 1u);
  EXPECT_EQ(in["clips_skipped"][0]["clip"], d);
  EXPECT_EQ(in["skipped_by_reason"]["frame gaps"], 1);
  EXPECT_EQ(in["clips_unlabelled_count"], 0);  // the skipped clip is accounted for
  ASSERT_EQ(in["length_mismatch"].size(), 1u);
  EXPECT_EQ(in["length_mismatch"][0]["head"], "camera");
  EXPECT_EQ(in["length_mismatch"][0]["clip"], a);
  EXPECT_EQ(in["length_mismatch"][0]["label_frames"].get<std::size_t>() + 10,
            in["length_mismatch"][0]["anno_frames"].get<std::size_t>());
  ASSERT_EQ(in["unreadable_label_files"].size(), 1u);
  EXPECT_EQ(in["unreadable_label_files"][0]["clip"], b);
  EXPECT_EQ(in["unreadable_label_files"][0]["head"], "drivemoe6");
  ASSERT_EQ(in["missing_head_files"].size(), 1u);
  EXPECT_EQ(in["missing_head_files"][0]["clip"], c);
  EXPECT_EQ(in["missing_head_files"][0]["head"], "drivemoe7");
  // The short camera file no longer matches its provenance either.
  EXPECT_EQ(in["provenance"]["length_mismatch_count"], 1);
  EXPECT_EQ(in["errors"], 4);
  EXPECT_EQ(au["checks"]["failed"], Json::parse("[\"max_integrity_errors\"]"));
}

}  // namespace
