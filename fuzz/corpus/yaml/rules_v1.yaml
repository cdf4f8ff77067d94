# dmoe router-label rules, version 1.
#
# Every threshold of the camera-view rules (Vision router) and of the per-frame
# skill labels (Action router) lives here. Loaded and validated in one place
# (rules/src/rules_config.cpp): an unknown key, a wrong type or a value out of
# range is an error naming this file and the key (exit 78). The config hash in
# every output is sha256 of the canonical form of the validated values (key
# order, comments and number spelling do not change it).
#
# Sources of the defaults (../shared/reference/drivemoe-implementation.md §2.2):
# the DriveMoE rules are published as text only; the constants marked "B2DVL"
# are Bench2Drive-VL's hyper_params.py values the reference calls plausible
# (unverified for DriveMoE); the rest are ours, calibrated on the upstream
# camera-label files (../shared/fixtures/drivemoe-camera-labels/SUMMARY.md).
# Distances in metres, angles in degrees, speeds in m/s, times in frames (10 Hz).

schema_version: 1
name: rules_v1

camera:
  # Rule priority: evaluated in this order, the first rule that fires gives the
  # frame's label; NULL when none fires (NULL maps to the back view in training,
  # drivemoe-implementation.md §2.1). Each name must appear exactly once; a rule
  # left out is disabled.
  priority: [emergency_vehicle, junction_turn, merge_cut_in, lane_change]

  # "The camera that faces a point": over the frame's six camera sensors (pose
  # yaw and FOV from anno `sensors`), the one whose view holds the point most
  # centrally. score "margin" = |bearing| - fov/2 (deepest inside the view
  # wins; a wide back camera is not penalised), "ratio" = |bearing| / (fov/2).
  # When CAM_FRONT (always an input, never a label) wins, the rule does not
  # fire. Ties within tie_epsilon go to the first camera in tie_order.
  facing:
    score: margin
    tie_epsilon: 1.0e-6
    tie_order: [CAM_FRONT_LEFT, CAM_FRONT_RIGHT, CAM_BACK_LEFT, CAM_BACK_RIGHT, CAM_BACK, CAM_FRONT]

  # "The front-side / rear-side camera of a side": the camera whose yaw relative
  # to the ego (pose from anno `sensors`) is on that side and between
  # front_min_yaw and 90 deg (front-side) or 90 deg and rear_max_yaw
  # (rear-side), the one nearest the front when several are. The Bench2Drive
  # rig (bench2drive-format.md §3) has CAM_FRONT at 0, FL/FR at -/+55, BL/BR
  # at -/+110, CAM_BACK at 180: the windows keep the front and back cameras out.
  side_camera:
    front_min_yaw: 10.0
    rear_max_yaw: 170.0

  # Ego lane from the HD map: the centre line nearest to the ego actor origin
  # among those within max_distance whose heading is within heading_tolerance
  # of the ego yaw (preferring the ego box's own road_id/lane_id), else the
  # nearest of any heading. A lane whose heading differs from the ego's by more
  # than opposite_angle is "opposing".
  lane:
    lane_width: 3.5             # B2DVL CARLA_LANE_WIDTH
    max_distance: 2.5           # ego origin to its lane centre
    search_radius: 7.0          # lanes looked at around the ego (neighbours are one lane width away)
    heading_tolerance: 45.0
    opposite_angle: 120.0       # B2DVL OPPOSITE_ANGLE_THRESHOLD
    # Neighbour lanes (in lane widths): a centre line at most neighbour_max_along
    # ahead or behind the ego and neighbour_min_offset..neighbour_max_offset
    # beside it, the one nearest to one lane width.
    neighbour_min_offset: 0.5
    neighbour_max_offset: 1.5
    neighbour_max_along: 1.0
    # Placing a point (an obstacle) on the ego lane: the walk along the lane
    # reaches projection_slack lane widths past the point; a point more than
    # projection_max_distance lane widths from the walked centre line, or more
    # than projection_max_overshoot metres past its ends, is placed in the ego
    # frame instead (straight-road approximation).
    projection_slack: 2.0
    projection_max_distance: 2.0
    projection_max_overshoot: 1.0

  # Rule "junction_turn" (paper rule 1): ego in a junction and command LEFT/RIGHT
  # -> the front-side camera on the turn side (the side is found from the
  # sensor yaws, not from the names).
  junction_turn:
    extend_distance: 8.0        # B2DVL JUNCTION_EXTEND_DISTANCE: this close to a junction (ahead or behind along the lane) counts as in it
    latch_in_junction: true     # inside the junction, keep the last LEFT/RIGHT command (the near node leaves the turn before the ego does)
    use_command_far: false      # also fire on command_far (default: command_near only)
    fire_without_map: true      # no map: a LEFT/RIGHT command alone fires (CARLA assigns LEFT/RIGHT only at junctions)

  # Rule "lane_change" (paper rule 2): fires on (a) command CHANGELANELEFT /
  # CHANGELANERIGHT, (b) an obstacle ahead in the ego lane, (c) the ego not in
  # the route's target lane (the lane of the near route node). Same-direction
  # target lane -> rear-side camera of that side; opposing lane involved ->
  # front-side camera of that side.
  lane_change:
    use_command: true
    command_min_heading: 1.0    # (a) counts once the ego heads this much (deg) towards that side of its lane (0: the command alone)
    obstacle_distance: 40.0     # obstacles ahead up to this far (B2DVL SAME_LANE_CONSIDER_RADIUS is 25; experts start bypassing earlier)
    corridor_half_width: 1.5    # an obstacle footprint reaching within this of the ego lane centre is "in the lane"
    # A cheap prefilter in the ego lane's direction comes first: the footprint within
    # corridor_half_width + prefilter_slack lane widths + prefilter_curve_slack per
    # metre ahead (room for the lane to curve; 0.27 ~ tan 15 deg) goes on to the test
    # along the lane centre line.
    prefilter_slack: 1.0
    prefilter_curve_slack: 0.27
    obstacle_max_speed: 0.5     # vehicles slower than this are obstacles ...
    slow_base_types: [bicycle]  # ... and these base types when slower than slow_speed (HazardAtSideLane bicycles)
    slow_speed: 4.0
    prop_prefixes: [static.prop.]   # traffic_sign props (cones, warnings, debris) are obstacles
    queue_junction_distance: 10.0   # a stopped dynamic vehicle this close before a junction is a queue, not an obstacle
    queue_light_not_green: true     # a stopped dynamic vehicle while a light affecting the ego is not green is a queue
    target_lane_margin: 0.75    # near route node lateral offset beyond lane_width/2 + this -> not in the target lane
    node_max_behind: 1.0        # (c) the near route node is used while at most this far behind the ego
    return_clear_behind: 6.0    # B2DVL LANE_CHANGE_PARKING_EXIT_BACK_DANGER_DISTANCE: return only when the target lane is clear this far behind
    return_clear_ahead: 40.0    # ... and this far ahead (an obstacle not yet passed blocks the return)
    return_min_heading: 1.5     # on a lane, the return fires only while the ego heads at least this much towards the target lane
    return_min_rate: 0.1        # (no map: while its offset to the route node shrinks at least this fast, m/s)
    occupy_opposing: true       # while the ego drives in an opposing lane: front-side camera of the side it moved to
    # Hysteresis: a lane change in progress keeps the label of the previous
    # frame's lane change (same side and camera) while the ego still heads at
    # least continue_min_heading towards that side relative to its lane (no
    # lane: while its offset to the route node shrinks at return_min_rate and
    # is still above target_lane_margin) --
    # through the lane boundary, where the obstacle leaves the ego lane or the
    # command ends, until it runs parallel to its new lane.
    continue_while_moving: true
    continue_min_heading: 3.0   # deg; a settled ego tracks its lane within ~1-2 deg, a lane change runs at 5-15 deg

  # Rule "merge_cut_in" (paper rule 3), only for the scenario types listed: the
  # merge location is where another same-direction lane joins (or leaves) the
  # ego's road at the junction ahead (up to junction_ahead) or behind (up to
  # junction_behind); the label is the camera facing it. Without a map, or when
  # no such lane is found, a converging vehicle beside the ego is the merge
  # location.
  merge_cut_in:
    scenarios: [HighwayCutIn, HighwayExit, InterurbanActorFlow, InterurbanAdvancedActorFlow, MergerIntoSlowTraffic,
                MergerIntoSlowTrafficV2, EnterActorFlow]
    junction_ahead: 40.0
    junction_behind: 30.0
    location_ahead: 60.0        # the merge location itself at most this far ahead (unless the ego is on the junction lane)
    search_radius: 15.0         # around the start and the end of the junction lane, for the joining lane
    same_heading_tolerance: 60.0
    max_lateral: 7.5            # B2DVL HIGHWAY_MEET y window
    max_distance: 20.0          # B2DVL HIGHWAY_MEET_MAX_DISTANCE (vehicle candidates)
    min_actor_speed: 1.0
    min_converge_angle: 3.0     # a vehicle heading this much towards the ego lane is converging ...
    max_converge_angle: 90.0    # ... and at most this much off the ego heading (not oncoming)
    side_sample_distance: 10.0  # the joining lane's side: where it lies relative to the path this far before (merge) / after (diverge) the meeting point

  # Rule "emergency_vehicle" (paper rule 4): an ambulance / firetruck / police
  # car (by type_id) moving at least min_speed within max_distance, approaching
  # (closing speed >= min_closing_speed) when require_approaching -> the camera
  # facing it. A stopped police car (Accident scenarios) does not fire.
  emergency_vehicle:
    max_distance: 60.0
    min_speed: 3.0
    require_approaching: true
    min_closing_speed: 0.5
    keep_while_beside: 10.0     # still fires while it passes beside the ego (|x| below this), approaching or not

  # Temporal smoothing, applied in this order after the per-frame rules:
  # hold a label for hold_frames after its rule stops firing; fill NULL gaps of
  # at most fill_gap_frames between two runs of the same label; turn non-NULL
  # runs shorter than min_run_frames into NULL (1 = off).
  smoothing:
    hold_frames: 0
    fill_gap_frames: 2
    min_run_frames: 1

skills:
  # drivemoe7 (per frame): a frame inside the scenario's active part gets the
  # scenario's class, every other frame NORMAL. The active part is the span
  # from the first to the last frame on which one of the class's triggers
  # fires, widened by pre_frames / post_frames. Triggers: the camera rules
  # (junction_turn, merge_cut_in, lane_change, emergency_vehicle: the raw,
  # unsmoothed rule fired), hazard_ahead (a vehicle, bicycle or walker ahead in
  # the ego corridor within hazard_distance), traffic_control (a traffic light
  # or stop/yield sign with affects_ego within traffic_control_distance),
  # junction (ego in a junction, map), clip_start (frame 0).
  active_part:
    pre_frames: 10
    post_frames: 10
    no_trigger: whole_clip      # whole_clip | none: what a clip whose triggers never fire gets
    hazard_distance: 20.0
    hazard_corridor_half_width: 2.25   # B2DVL FRONT_Y_OFFSET
    hazard_crossing_angle: 30.0        # a vehicle in the corridor is a hazard when crossing/turning this much, or stopped
    traffic_control_distance: 30.0
    triggers:
      MERGING: [junction_turn, merge_cut_in, lane_change]
      PARKING_EXIT: [clip_start, lane_change]
      OVERTAKING: [lane_change]
      EMERGENCY_BRAKE: [hazard_ahead, emergency_vehicle]
      GIVEWAY: [emergency_vehicle, hazard_ahead, junction_turn, lane_change]
      TRAFFIC_SIGN: [traffic_control, junction]

  # Label of an unknown scenario name (not in the 44 types, aliases or typos)
  # or of NoScenario clips, per scheme. --strict makes an unknown name an error.
  fallback:
    b2d5: []
    drivemoe6: TRAFFIC_SIGN
    drivemoe7: NORMAL
    scenario13: TRAFFIC_SIGN
    scenario44: UNKNOWN
