// The LABELS folder (layout and reader) and its records: manifest,
// provenance, and the truth sidecar of synthetic clips: round trips and
// refusals that name the file and the field.
#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/labels/labels_folder.h"
#include "dmoe/labels/layout.h"
#include "dmoe/labels/manifest.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/labels/truth.h"
#include "test_support.h"

namespace dmoe::labels {
namespace {
namespace fs = std::filesystem;

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kDataErr) << e.what();
    return e.field();
  }
  return "(accepted)";
}

TEST(Layout, PathsRelativeToLabels) {
  EXPECT_EQ(camera_label_path("C"), "camera_labels/C.json");
  EXPECT_EQ(scenario_label_path("C"), "scenario_labels/C.json");
  EXPECT_EQ(skill_label_path("b2d5", "C"), "skill_labels/b2d5/C.json");
  EXPECT_EQ(provenance_path("C"), "provenance/C.jsonl");
  EXPECT_EQ(shard_manifest_name(1, 3), "manifest.shard-00001-of-00003.json");
  EXPECT_TRUE(is_shard_manifest_name(shard_manifest_name(0, 2)));
  EXPECT_FALSE(is_shard_manifest_name("manifest.json"));
  EXPECT_TRUE(valid_scheme_name("my-scheme_2"));
  EXPECT_FALSE(valid_scheme_name("my scheme"));
}

TEST(LabelsFolder, FindsHeadsInOrderAndSkipsWhatIsNoClip) {
  test::TempDir dir;
  const fs::path L = dir / "labels";
  write_file_atomic(L / camera_label_path("B"), "{}");
  write_file_atomic(L / camera_label_path("A"), "{}");
  write_file_atomic(L / "camera_labels" / ".hidden.json", "{}");
  write_file_atomic(L / scenario_label_path("A"), "{}");
  write_file_atomic(L / skill_label_path("mine", "A"), "{}");
  write_file_atomic(L / skill_label_dir("mine") / "classes.json", R"(["b", "a"])");
  write_file_atomic(L / skill_label_path("b2d5", "A"), "{}");
  write_file_atomic(L / skill_label_path("drivemoe7", "A"), "{}");
  write_file_atomic(L / provenance_path("A"), "{}");
  const LabelsFolder f = LabelsFolder::open(L);
  EXPECT_FALSE(f.flat());
  std::vector<std::string> names;
  for (const LabelHead& h : f.heads()) names.push_back(h.name);
  EXPECT_EQ(names, (std::vector<std::string>{"camera", "drivemoe7", "b2d5", "mine"}));
  ASSERT_EQ(f.notes().size(), 1u);  // skill_labels/drivemoe7 ignored
  EXPECT_EQ(f.find("drivemoe7")->folder, "scenario_labels");
  EXPECT_EQ(f.find("b2d5")->scheme, SkillScheme::kB2d5);
  EXPECT_FALSE(f.find("mine")->scheme);
  EXPECT_EQ(f.clips(*f.find("camera")), (std::vector<std::string>{"A", "B"}));
  EXPECT_EQ(f.clips(*f.find("mine")), (std::vector<std::string>{"A"}));  // classes.json is no clip
  EXPECT_EQ(f.file(*f.find("b2d5"), "A"), L / "skill_labels/b2d5/A.json");
  EXPECT_EQ(f.classes(*f.find("mine")), (std::vector<std::string>{"b", "a"}));
  EXPECT_FALSE(f.classes(*f.find("b2d5")));
  EXPECT_EQ(f.provenance_clips(), (std::vector<std::string>{"A"}));

  write_file_atomic(L / skill_label_dir("mine") / "classes.json", R"(["b", "b"])");
  EXPECT_EQ(field_of([&] { f.classes(*f.find("mine")); }), "[1]");
  fs::create_directories(L / "skill_labels" / "bad name");
  EXPECT_EQ(field_of([&] { LabelsFolder::open(L); }), "scheme");
}

TEST(LabelsFolder, FlatUpstreamReleaseAndMissingFolders) {
  const LabelsFolder up = LabelsFolder::open(test::fixture("drivemoe-camera-labels"));
  EXPECT_TRUE(up.flat());
  ASSERT_EQ(up.heads().size(), 1u);
  EXPECT_TRUE(up.heads()[0].camera);
  EXPECT_EQ(up.clips(up.heads()[0]).size(), 86u);
  test::TempDir dir;
  EXPECT_TRUE(LabelsFolder::open(dir.path()).heads().empty());
  try {
    LabelsFolder::open(dir / "none");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ExitCode::kNoInput);
  }
}

ClipRecord sample_record(const std::string& clip, std::uint64_t frames, const char* map_status) {
  ClipRecord r;
  r.clip = clip;
  r.scenario = "Accident";
  r.scenario_type = "Accident";
  r.scenario_status = "known";
  r.town = "Town03";
  r.frames = frames;
  r.first_frame = 0;
  r.map = {"Town03", "maps/Town03_HD_map.npz", map_status, std::nullopt, frames};
  r.camera = {{"NULL", frames - 1}, {"CAM_BACK_LEFT", 1}};
  r.rules = {{"none", frames}, {"smoothed", 0}};
  r.drivemoe7 = {{"OVERTAKING", frames}};
  r.active_part = {"OVERTAKING", "triggers", 3, 9, 4};
  r.notes = {"a note"};
  return r;
}

TEST(Manifest, RoundTripsAndTotals) {
  Manifest m;
  m.tool_version = "0.1.0";
  m.config = {"rules_v1", 1, "abc", {{"camera", {{"priority", {"emergency_vehicle"}}}}}};
  m.schemes = {"b2d5", "drivemoe6"};
  m.shard = ShardRef{1, 2, 7};
  m.clips = {sample_record("B", 10, "loaded"), sample_record("A", 5, "missing")};
  m.clips[1].scenario_type.reset();
  m.clips[1].active_part = {"NORMAL", "fallback", std::nullopt, std::nullopt, std::nullopt};
  m.skipped = {{"Z", "frame gaps: 3 missing"}};
  const std::string text = format_manifest(m);
  EXPECT_EQ(text.back(), '\n');
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  EXPECT_EQ(j["format"], kManifestFormat);
  EXPECT_EQ(j["frames"], 15);
  EXPECT_EQ(j["clips"][0]["clip"], "A");  // sorted
  EXPECT_EQ(j["counts"]["camera"]["NULL"], 13);
  EXPECT_EQ(j["maps"]["clips_with_map"], 1);
  EXPECT_EQ(j["outputs"]["skill_labels"], "skill_labels/<scheme>/<clip>.json");
  const Manifest back = parse_manifest(text, "m.json");
  EXPECT_EQ(back.clips.size(), 2u);
  EXPECT_FALSE(back.clips[0].scenario_type);
  EXPECT_FALSE(back.clips[0].active_part.first);
  EXPECT_EQ(back.clips[1].active_part.last, 9u);
  EXPECT_EQ(back.shard->count, 2);
  EXPECT_EQ(back.config.values["camera"]["priority"][0], "emergency_vehicle");
  EXPECT_EQ(format_manifest(back), text);  // byte-exact

  nlohmann::ordered_json bad = j;
  bad["clips"][1]["map"].erase("status");
  EXPECT_EQ(field_of([&] { parse_manifest(bad.dump(), "m.json"); }), "clips[1].map.status");
  bad = j;
  bad["format"] = "other";
  EXPECT_EQ(field_of([&] { parse_manifest(bad.dump(), "m.json"); }), "format");
  EXPECT_EQ(field_of([&] { parse_manifest("[1]", "m.json"); }), "<root>");
}

TEST(Provenance, HeaderAndFramesRoundTrip) {
  ProvenanceHeader h;
  h.clip = "A";
  h.tool_version = "0.1.0";
  h.config_hash = "abc";
  h.schemes = {"b2d5"};
  h.record = sample_record("A", 2, "loaded");
  h.sizes = {{camera_label_path("A"), 40}, {skill_label_path("b2d5", "A"), 50}};
  std::string body;
  ProvenanceFrame f;
  f.i = 0;
  f.frame = 0;
  f.label = f.raw = "NULL";
  f.reason = "none";
  f.skill = "NORMAL";
  f.considered = {{"emergency_vehicle", false, "no_emergency_vehicle"}};
  append_provenance_frame(body, f);
  f.i = f.frame = 1;
  f.label = "CAM_BACK_LEFT";
  f.raw = "NULL";
  f.rule = "lane_change";
  f.reason = "lane_change_left";
  f.smoothing = "fill_gap";
  f.skill = "OVER\"TAKING";
  f.map = f.junction = true;
  f.lane = dataset::LaneKey{4, -1};
  f.triggers = {"lane_change", "junction"};
  f.considered = {{"lane_change", true, "left"}, {"merge_cut_in", false, "no_merge"}};
  f.evidence = ProvenanceEvidence{
      "17",   12.3456,    std::array<double, 2>{1.0, -2.5}, 33.33, dataset::LaneKey{4, -2}, std::nullopt, -1,
      "same", "rear_side"};
  append_provenance_frame(body, f);
  EXPECT_EQ(
      body.substr(body.find('\n') + 1),
      R"({"i":1,"frame":1,"label":"CAM_BACK_LEFT","raw":"NULL","rule":"lane_change","reason":"lane_change_left",)"
      R"("smoothing":"fill_gap","skill":"OVER\"TAKING","map":true,"lane":[4,-1],"junction":true,"opposing":false,)"
      R"("triggers":["lane_change","junction"],"considered":{"lane_change":"fired:left","merge_cut_in":"no_merge"},)"
      R"("evidence":{"actor":"17","distance":12.35,"ego_xy":[1.00,-2.50],"bearing":33.3,"target_lane":[4,-2],)"
      R"("side":"left","direction":"same","camera":"rear_side"}})"
      "\n");
  h.body_bytes = body.size();
  const std::string text = format_provenance_header(h) + "\n" + body;

  std::vector<std::string> seen;
  std::size_t headers = 0;
  parse_provenance(
      text, "p.jsonl",
      [&](const ProvenanceHeader& r) {
        ++headers;
        EXPECT_EQ(r.config_hash, "abc");
        EXPECT_EQ(r.sizes, h.sizes);
        EXPECT_EQ(r.body_bytes, body.size());
        EXPECT_EQ(format_provenance_header(r), format_provenance_header(h));
      },
      [&](const ProvenanceFrame& r, std::size_t line) {
        std::string again;
        append_provenance_frame(again, r);  // a read frame writes back byte-exactly
        seen.push_back(again);
        EXPECT_EQ(line, seen.size() + 1);
      });
  EXPECT_EQ(headers, 1u);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0] + seen[1], body);

  EXPECT_EQ(field_of([&] { parse_provenance("", "p.jsonl", {}, {}); }), "line 1");
  EXPECT_EQ(field_of([&] { parse_provenance("{\"format\": \"x\"}\n", "p.jsonl", {}, {}); }),
            "line 1: format");
  const std::string head = format_provenance_header(h) + "\n";
  EXPECT_EQ(field_of([&] { parse_provenance(head + "[1]\n", "p.jsonl", {}, {}); }), "line 2");
  EXPECT_EQ(field_of([&] { parse_provenance(head + "{\"rule\": 3}\n", "p.jsonl", {}, {}); }), "line 2: rule");
  EXPECT_EQ(field_of([&] { parse_provenance(head + "{\"considered\": {\"a\": 1}}\n", "p.jsonl", {}, {}); }),
            "line 2: considered.a");
}

TEST(Truth, SidecarRoundTrips) {
  SynthTruth t;
  t.clip = "Accident_Town03_Route1_Weather2";
  t.scenario = "Accident";
  t.town = "Town03";
  t.route_id = 1;
  t.weather_id = 2;
  t.seed = 18446744073709551615ull;
  t.frames = 2;
  t.ego_id = "101";
  t.intended_maneuvers = {"pass_obstacle"};
  t.roles = {{"obstacle", {"120", "121"}}};
  t.maneuver_frames = {{"follow_lane", 1}, {"pass_obstacle", 1}};
  t.labels = {{0, "follow_lane", {}, "NULL", false}, {1, "pass_obstacle", {"120"}, "CAM_FRONT_LEFT", true}};
  const std::string text = format_truth(t);
  const SynthTruth back = parse_truth(text, "t.json");
  EXPECT_EQ(back.seed, t.seed);
  EXPECT_EQ(back.roles, t.roles);
  ASSERT_EQ(back.labels.size(), 2u);
  EXPECT_EQ(back.labels[1].critical_camera, "CAM_FRONT_LEFT");
  EXPECT_TRUE(back.labels[1].opposite_lane);
  EXPECT_EQ(format_truth(back), text);

  nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  j["labels"][1].erase("frame");
  EXPECT_EQ(field_of([&] { parse_truth(j.dump(), "t.json"); }), "labels[1].frame");
  j = nlohmann::ordered_json::parse(text);
  j["format"] = "dmoe-synth-manifest";
  EXPECT_EQ(field_of([&] { parse_truth(j.dump(), "t.json"); }), "format");
}

}  // namespace
}  // namespace dmoe::labels
