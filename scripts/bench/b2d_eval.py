#!/usr/bin/python3
"""Baseline for scripts/bench/b2d_eval.sh: the official Bench2Drive evaluation
scripts' approach, re-implemented in plain Python 3 (stdlib only) from the
descriptions in ../shared/reference/bench2drive-format.md §6:

  tools/merge_route_json.py        -> merged.json (glob *.json, pop 'index',
                                      DS/SR over 220, sort by route_id desc)
  tools/ability_benchmark.py       -> merged_ability.json (routes sorted by
                                      town, first-match record lookup, v0.0.3 /
                                      v0.0.4 Traffic_Signs with a junction table)
  tools/efficiency_smoothness_benchmark.py::read_from_json -> Driving Efficiency
                                      (re-reads merged.json, regex per message)

Like the official tools it works file to file: merged.json is written, then
read back by the ability and efficiency steps. Smoothness (optional,
--metric-info) needs numpy. Prints a one-line JSON summary on stdout.

usage: b2d_eval.py RESULT_FOLDER --routes bench2drive220.xml --out OUT_DIR
                   [--ability-version 0.0.3|0.0.4] [--junctions FILE.csv]
                   [--metric-info DIR]
"""
import argparse
import csv
import glob
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

# bench2drive-format.md §5.2: scenario type -> abilities (the 0.0.3/0.0.4 dict).
O, M, E, G, T = "Overtaking", "Merging", "Emergency_Brake", "Give_Way", "Traffic_Signs"
TYPES = {
    "Accident": [O], "AccidentTwoWays": [O], "BlockedIntersection": [E, T], "ConstructionObstacle": [O],
    "ConstructionObstacleTwoWays": [O], "ControlLoss": [E], "CrossingBicycleFlow": [M, T],
    "DynamicObjectCrossing": [E], "EnterActorFlow": [M, T], "HardBreakRoute": [E], "HazardAtSideLane": [O],
    "HazardAtSideLaneTwoWays": [O], "HighwayCutIn": [M], "HighwayExit": [M], "InterurbanActorFlow": [M],
    "InterurbanAdvancedActorFlow": [M], "InvadingTurn": [G], "MergerIntoSlowTraffic": [M],
    "MergerIntoSlowTrafficV2": [M], "NonSignalizedJunctionLeftTurn": [M, T],
    "NonSignalizedJunctionLeftTurnEnterFlow": [M, T], "NonSignalizedJunctionRightTurn": [M, T],
    "OppositeVehicleRunningRedLight": [E, T], "OppositeVehicleTakingPriority": [E, T], "ParkedObstacle": [O],
    "ParkedObstacleTwoWays": [O], "ParkingCrossingPedestrian": [E], "ParkingCutIn": [E], "ParkingExit": [M],
    "PedestrianCrossing": [E, T], "SequentialLaneChange": [M], "SignalizedJunctionLeftTurn": [M, T],
    "SignalizedJunctionLeftTurnEnterFlow": [M, T], "SignalizedJunctionRightTurn": [M, T], "StaticCutIn": [E],
    "T_Junction": [T], "VanillaNonSignalizedTurn": [T], "VanillaNonSignalizedTurnEncounterStopsign": [T],
    "VanillaSignalizedTurnEncounterGreenLight": [T], "VanillaSignalizedTurnEncounterRedLight": [T],
    "VehicleOpensDoorTwoWays": [O], "VehicleTurningRoute": [E, T], "VehicleTurningRoutePedestrian": [E, T],
    "YieldToEmergencyVehicle": [G],
}
ABILITY = {a: [t for t, abl in TYPES.items() if a in abl] for a in (O, M, E, G, T)}


def is_success(rd):
    if rd["status"] not in ("Completed", "Perfect"):
        return False
    for k, v in rd["infractions"].items():
        if len(v) > 0 and k != "min_speed_infractions":
            return False
    return True


def merge_route_json(folder, out_dir):
    records, scores, success = [], [], 0
    for path in glob.glob(os.path.join(folder, "*.json")):
        if "merged.json" in path:
            continue
        with open(path) as f:
            data = json.load(f)
        if "_checkpoint" not in data:  # the official script would crash here
            continue
        for rd in data["_checkpoint"]["records"]:
            rd.pop("index")
            records.append(rd)
            scores.append(rd["scores"]["score_composed"])
            success += is_success(rd)
    records = sorted(records, key=lambda d: d["route_id"], reverse=True)
    merged = {"_checkpoint": {"records": records}, "driving score": sum(scores) / 220,
              "success rate": success / 220, "eval num": len(scores)}
    path = os.path.join(out_dir, "merged.json")
    with open(path, "w") as f:
        json.dump(merged, f, indent=4)
    return path


def read_junctions(path):
    table = {}
    if not path:
        return table
    with open(path) as f:
        rows = csv.DictReader(line for line in f if line.strip() and not line.lstrip().startswith("#"))
        for row in rows:
            row = {k.strip(): v.strip() for k, v in row.items()}
            if "first_junction_index" in row:
                table[row["route_id"]] = float(int(row["first_junction_index"]) + 8) / float(
                    int(row["dense_route_length"]))
            else:
                table[row["route_id"]] = float(row["junction_completion"])
    return table


def get_route_result(records, route_id):
    for record in records:  # linear search per route, as the official script does
        if record["route_id"].split("_")[1] == route_id:
            return record
    return None


def ability_benchmark(merged_path, routes_file, version, junctions):
    with open(merged_path) as f:
        records = json.load(f)["_checkpoint"]["records"]
    routes = sorted(ET.parse(routes_file).getroot().findall("route"), key=lambda x: x.get("town"))
    stat = {a: [0, 0.0] for a in ABILITY}
    crashed, needs_table = [], False
    for route in routes:
        stype = route.find("scenarios").find("scenario").get("type")
        rid = route.get("id")
        record = get_route_result(records, rid)
        if record is None:
            crashed.append((stype, rid))
            continue
        ok = is_success(record)
        for a, types in ABILITY.items():
            if stype in types:
                stat[a][1] += 1
                stat[a][0] += ok
        if stype in ABILITY[T] and (version == "0.0.3" or not ok):
            if rid not in junctions:
                needs_table = True
                continue
            passed = (record["scores"]["score_route"] / 100.0 > junctions[rid]
                      and not record["infractions"]["stop_infraction"] and not record["infractions"]["red_light"])
            if version == "0.0.3":
                stat[T][1] += 1
                stat[T][0] += passed
            elif passed:
                stat[T][0] += 1
    res = {}
    for a, (s, n) in stat.items():
        res[a] = "needs junction table" if a == T and needs_table else float(s) / float(n)
    res["mean"] = "needs junction table" if needs_table else sum(res.values()) / 5
    return res, crashed


def read_efficiency(merged_path):
    with open(merged_path) as f:
        records = json.load(f)["_checkpoint"]["records"]
    eff = []
    for rd in records:
        msgs = rd["infractions"]["min_speed_infractions"]
        if not msgs:
            continue
        vals = []
        for m in msgs:
            v = float(re.search(r"\b\d+\.?\d*%", m).group()[:-1])
            if v > 1000:
                continue
            vals.append(v)
        eff.append(sum(vals) / len(vals))
    return sum(eff) / len(eff)


def read_smoothness(merged_path, metric_dir):
    import numpy as np  # only here: smoothness needs numpy (the official script uses scipy)

    def sg(x, w, deriv):
        n, h = len(x), w // 2
        out = np.empty(n)
        for i in range(h, n - h):
            c = np.polyfit(np.arange(-h, h + 1), x[i - h:i + h + 1], 2)
            out[i] = np.polyval(np.polyder(c) if deriv else c, 0.0)
        t = np.arange(w, dtype=float)
        for lo, pos in ((0, t[:h]), (n - w, t[h:])):
            c = np.polyfit(t, x[lo:lo + w], 2)
            out[lo + int(pos[0]):lo + int(pos[-1]) + 1] = np.polyval(np.polyder(c) if deriv else c, pos)
        return out / 0.1 if deriv else out

    def comfortable(fr):
        w = min(7, len(fr))
        acc = np.array([f["acceleration"] for f in fr], dtype=float)[:, :2]
        lon = (acc * np.array([f["forward_vector"] for f in fr], dtype=float)[:, :2]).sum(axis=1)
        lat = (acc * np.array([f["right_vector"] for f in fr], dtype=float)[:, :2]).sum(axis=1)
        mag = np.linalg.norm(acc, axis=1)
        yaw = sg(np.unwrap(np.array([f["angular_velocity"][2] for f in fr], dtype=float)), w, 0)
        lon_s, lat_s, mag_s = sg(lon, w, 0), sg(lat, w, 0), sg(mag, w, 0)
        jerk, lon_jerk = sg(mag_s, w, 1), sg(lon_s, w, 1)
        return bool(np.all((lon_s > -4.05) & (lon_s < 2.40) & (lat_s > -4.89) & (lat_s < 4.89)
                           & (np.abs(jerk) < 8.37) & (np.abs(lon_jerk) < 4.13) & (np.abs(yaw) < 1.93)
                           & (np.abs(yaw) < 0.95)))

    with open(merged_path) as f:
        records = json.load(f)["_checkpoint"]["records"]
    scores = []
    for rd in records:
        with open(os.path.join(metric_dir, rd["save_name"], "metric_info.json")) as f:
            d = json.load(f)
        fr = [d[k] for k in d]
        if len(fr) <= 20:
            scores.append(1.0 if comfortable(fr) else 0.0)
        else:
            k = len(fr) // 20
            scores.append(sum(comfortable(fr[i * 20:(i + 1) * 20]) for i in range(k)) / k)
    return sum(scores) / len(scores)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("folder")
    p.add_argument("--routes", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--ability-version", default="0.0.3", choices=["0.0.3", "0.0.4"])
    p.add_argument("--junctions")
    p.add_argument("--metric-info")
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    merged = merge_route_json(a.folder, a.out)
    ability, crashed = ability_benchmark(merged, a.routes, a.ability_version, read_junctions(a.junctions))
    ability["Driving Efficiency"] = read_efficiency(merged)
    if a.metric_info:
        ability["Driving Smoothness"] = read_smoothness(merged, a.metric_info)
    ability["crashed"] = crashed
    with open(os.path.join(a.out, "merged_ability.json"), "w") as f:
        json.dump(ability, f, indent=4)
    with open(merged) as f:
        m = json.load(f)
    summary = {"driving score": m["driving score"], "success rate": m["success rate"], "eval num": m["eval num"]}
    summary.update(ability)
    print(json.dumps(summary))


if __name__ == "__main__":
    sys.exit(main())
