# dmoe audit thresholds and report settings, version 1.
# `dmoe audit LABELS --data DATA --config audit/config/audit_v1.yaml ...`
# The built-in defaults are exactly this file (tested). Unknown keys are an
# error (exit 78, file and key named). A threshold set to null is disabled.
# The config hash (sha256 of the canonical JSON of these values) is recorded
# in audit.json under provenance.inputs.audit_config.
schema_version: 1
name: audit_v1

# A breach of any of these gives exit code 3; the failed checks are listed in
# audit.json ("checks") and in the stdout summary.
thresholds:
  # Integrity problems: label files that cannot be read, whose length differs
  # from the clip's anno frame count, or that hold values outside the head's
  # classes; clips of DATA without labels that the manifest does not list as
  # skipped. At most this many.
  max_integrity_errors: 0
  # Camera labels vs the synthetic truth (synth_truth.json, --truth): raw
  # agreement and Cohen's kappa on the frames whose maneuver is listed in
  # truth.compare_maneuvers.
  min_agreement_truth: 0.90
  min_kappa_truth: null
  # LABELS vs --against OTHER_LABELS, for each head of `heads` present in both.
  min_agreement_against: null
  min_kappa_against: 0.60
  # Temporal consistency, for each head of `heads` (per-frame heads): label
  # flips / frame transitions, and the share of frames lying in isolated
  # short segments (temporal.short_segment_frames, not touching a clip border).
  max_flip_rate: 0.05
  max_isolated_frame_share: 0.02
  # The heads the against/temporal thresholds apply to.
  heads: [camera, drivemoe7]

# Class-balance warnings (reported, never an exit code).
balance:
  warn_majority_share: 0.80   # ecosystem.md §3.1: flag > 80/20 imbalance
  warn_min_entropy: 0.50      # normalized entropy H / ln(k)

temporal:
  short_segment_frames: 2     # "isolated 1-2 frame segments"
  heads: [camera, drivemoe7]  # per-frame heads analysed

truth:
  # Sidecar maneuvers compared for min_agreement_truth / min_kappa_truth;
  # [] = every maneuver (the sidecar's critical_camera follows the paper's
  # camera rules for all of them, synth/README.md). Every frame is reported.
  compare_maneuvers: []
  # Only frames whose sidecar critical_camera names a view (not NULL) count for
  # the thresholds, as tests/annotate/synth_agreement_test.cpp does.
  side_views_only: true
  # The sidecar names CAM_FRONT when no side view matters; the labels write NULL.
  front_view_label: "NULL"

agreement:
  worst_clips: 10             # clips listed per head, lowest agreement first
  examples_per_clip: 5        # disagreeing frame indices listed per worst clip

rules:
  examples_per_pair: 3        # example clip:frame ids per overlapping rule pair

pictures:
  max_samples: 12             # frames drawn (BEV + contact sheet), chosen by --seed
  future_frames: 40           # ego future drawn from the next anno frames (4 s at 10 Hz)
  bev_range_m: 40.0           # half-width of the BEV window
  bev_pixels: 480             # BEV image side
  tile_width: 320             # one camera of the contact sheet (height 9/16 of it)
