#!/usr/bin/env python3
"""Plain single-process Python labeller: the baseline for `dmoe annotate`.

For every clip of DATA_ROOT (folders with anno/), reads each anno/NNNNN.json.gz
with json.load(gzip.open(p)), labels it with the rules reduced to lookups
(camera: the near command LEFT/RIGHT -> front-left/right, CHANGELANELEFT/RIGHT ->
back-left/right, else NULL; scenario: the clip name's scenario -> its drivemoe6
class), and writes camera_labels/<clip>.json and scenario_labels/<clip>.json with
json.dumps(indent=4). Prints {"frames", "seconds", "frames_per_s"} as JSON.

Usage: annotate_py.py DATA_ROOT OUT
"""
import gzip
import json
import os
import sys
import time

CAMERA = {1: "CAM_FRONT_LEFT", 2: "CAM_FRONT_RIGHT", 5: "CAM_BACK_LEFT", 6: "CAM_BACK_RIGHT"}
SKILL = {}
for cls, names in {
    "MERGING": "CrossingBicycleFlow EnterActorFlow HighwayExit InterurbanActorFlow HighwayCutIn "
    "InterurbanAdvancedActorFlow MergerIntoSlowTraffic MergerIntoSlowTrafficV2 NonSignalizedJunctionLeftTurn "
    "NonSignalizedJunctionRightTurn NonSignalizedJunctionLeftTurnEnterFlow LaneChange SignalizedJunctionLeftTurn "
    "SignalizedJunctionRightTurn SignalizedJunctionLeftTurnEnterFlow",
    "PARKING_EXIT": "ParkingExit",
    "OVERTAKING": "Accident AccidentTwoWays ConstructionObstacle ConstructionObstacleTwoWays HazardAtSideLane "
    "HazardAtSideLaneTwoWays ParkedObstacle ParkedObstacleTwoWays VehicleOpensDoorTwoWays",
    "EMERGENCY_BRAKE": "BlockedIntersection DynamicObjectCrossing HardBreakRoute OppositeVehicleTakingPriority "
    "OppositeVehicleRunningRedLight ParkingCutIn PedestrianCrossing ParkingCrossingPedestrian StaticCutIn "
    "VehicleTurningRoute VehicleTurningRoutePedestrian ControlLoss",
    "GIVEWAY": "InvadingTurn YieldToEmergencyVehicle",
    "TRAFFIC_SIGN": "TJunction VanillaSignalizedTurnEncounterGreenLight VanillaSignalizedTurnEncounterRedLight "
    "VanillaNonSignalizedTurn VanillaNonSignalizedTurnEncounterStopsign",
}.items():
    for n in names.split():
        SKILL[n] = cls


def clips(root):
    out = []
    for d in sorted(os.listdir(root)):
        p = os.path.join(root, d)
        if os.path.isdir(os.path.join(p, "anno")):
            out.append(p)
        elif os.path.isdir(p):
            for e in sorted(os.listdir(p)):
                q = os.path.join(p, e)
                if os.path.isdir(os.path.join(q, "anno")):
                    out.append(q)
    return out


def main():
    root, out = sys.argv[1], sys.argv[2]
    os.makedirs(os.path.join(out, "camera_labels"), exist_ok=True)
    os.makedirs(os.path.join(out, "scenario_labels"), exist_ok=True)
    t0 = time.perf_counter()
    frames = 0
    for clip in clips(root):
        name = os.path.basename(clip)
        skill = SKILL.get(name.split("_")[0], "NORMAL")
        anno = os.path.join(clip, "anno")
        cam, sc = {}, {}
        for i, f in enumerate(sorted(x for x in os.listdir(anno) if x.endswith(".json.gz"))):
            with gzip.open(os.path.join(anno, f), "rt") as fh:
                d = json.load(fh)
            cam[str(i)] = CAMERA.get(d.get("command_near"), "NULL")
            sc[str(i)] = skill
            frames += 1
        with open(os.path.join(out, "camera_labels", name + ".json"), "w") as fh:
            fh.write(json.dumps(cam, indent=4))
        with open(os.path.join(out, "scenario_labels", name + ".json"), "w") as fh:
            fh.write(json.dumps(sc, indent=4))
    dt = time.perf_counter() - t0
    print(json.dumps({"frames": frames, "seconds": dt, "frames_per_s": frames / dt if dt > 0 else 0.0}))


if __name__ == "__main__":
    main()
