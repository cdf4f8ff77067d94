// The fields of every record of dmoe_labels, each listed once in JSON key
// order (private; record_json.h writes and reads them). Keep a new field's
// place in the list where it belongs in the file: the writer follows it.
#pragma once

#include "dmoe/labels/manifest.h"
#include "dmoe/labels/provenance.h"
#include "dmoe/labels/truth.h"
#include "record_json.h"

namespace dmoe::labels {

template <typename V>
void visit_fields(ClipMapRecord& m, V& v) {
  v("town", m.town);
  v("file", m.file, detail::Empty::kNull);
  v("status", m.status);
  v("error", m.error);
  v("frames_on_lane", m.frames_on_lane);
}

template <typename V>
void visit_fields(ActivePartRecord& a, V& v) {
  v("class", a.cls);
  v("how", a.how);
  v("first", a.first);
  v("last", a.last);
  v("trigger_frames", a.trigger_frames);
}

template <typename V>
void visit_fields(ClipRecord& r, V& v) {
  v("clip", r.clip);
  v("scenario", r.scenario);
  v("scenario_type", r.scenario_type, detail::Empty::kNull);
  v("scenario_status", r.scenario_status);
  v("town", r.town);
  v("frames", r.frames);
  v("first_frame", r.first_frame);
  v("frame_gaps", r.frame_gaps);
  v("map", r.map);
  v("camera", r.camera);
  v("rules", r.rules);
  v("drivemoe7", r.drivemoe7);
  v("active_part", r.active_part);
  v("rig_fallback_frames", r.rig_fallback_frames);
  v("notes", r.notes);
}

template <typename V>
void visit_fields(RulesConfigRef& c, V& v) {
  v("name", c.name);
  v("schema_version", c.schema_version);
  v("hash", c.hash);
  v("values", c.values);
}

template <typename V>
void visit_fields(ShardRef& s, V& v) {
  v("index", s.index);
  v("count", s.count);
  v("clips_total", s.clips_total);
}

template <typename V>
void visit_fields(SkippedClip& s, V& v) {
  v("clip", s.clip);
  v("reason", s.reason);
}

// After "format" and "version".
template <typename V>
void visit_fields(ProvenanceHeader& h, V& v) {
  v("clip", h.clip);
  v("tool_version", h.tool_version);
  v("config_hash", h.config_hash);
  v("schemes", h.schemes);
  v("record", h.record);
  v("sizes", h.sizes);
  v("body_bytes", h.body_bytes);
}

template <typename V>
void visit_fields(TruthFrame& f, V& v) {
  v("frame", f.frame);
  v("maneuver", f.maneuver);
  v("actors", f.actors);
  v("critical_camera", f.critical_camera);
  v("opposite_lane", f.opposite_lane);
}

// After "format" and "version".
template <typename V>
void visit_fields(SynthTruth& t, V& v) {
  v("clip", t.clip);
  v("scenario", t.scenario);
  v("town", t.town);
  v("route_id", t.route_id);
  v("weather_id", t.weather_id);
  v("seed", t.seed);
  v("fps", t.fps);
  v("frames", t.frames);
  v("ego_id", t.ego_id);
  v("intended_maneuvers", t.intended_maneuvers);
  v("roles", t.roles);
  v("maneuver_frames", t.maneuver_frames);
  v("collision_frames", t.collision_frames);
  v("labels", t.labels);
}

}  // namespace dmoe::labels
