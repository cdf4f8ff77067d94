// Python snippets shared by the HD-map and lane-index tests: they write maps in
// exactly the structure of bench2drive-format.md §4 with
//   np.savez_compressed(path, arr=np.array(list(d.items()), dtype=object)).
#pragma once

namespace dmoe::dataset::testmaps {

// Helpers: line()/arc() sample a centre line every 0.05 m, center()/marking()
// build segment dicts, save() writes the npz.
inline const char* kMapLib = R"PY(
import sys, math, os
import numpy as np

def line(x0, y0, x1, y1, step=0.05, junction=lambda x, y: False, z=0.0, flag=True):
    n = max(1, int(round(math.hypot(x1 - x0, y1 - y0) / step)))
    yaw = math.degrees(math.atan2(y1 - y0, x1 - x0))
    out = []
    for i in range(n + 1):
        t = i / n
        x, y = x0 + t * (x1 - x0), y0 + t * (y1 - y0)
        p = ((x, y, z), (0.0, 0.0, yaw))
        out.append(p + (bool(junction(x, y)),) if flag else p)
    return out

def arc(cx, cy, r, a0, a1, step=0.05, junction=True, z=0.0):
    # counter-clockwise in (x, y) when a1 > a0; the heading is the tangent
    n = max(1, int(round(abs(a1 - a0) * r / step)))
    out = []
    for i in range(n + 1):
        a = a0 + (a1 - a0) * i / n
        x, y = cx + r * math.cos(a), cy + r * math.sin(a)
        yaw = math.degrees(a + (math.pi / 2 if a1 > a0 else -math.pi / 2))
        out.append(((x, y, z), (0.0, 0.0, yaw), bool(junction)))
    return out

def center(points, topology=(), ttype='Normal', left=(None, None), right=(None, None)):
    return {'Points': points, 'Type': 'Center', 'Color': 'White', 'Topology': list(topology),
            'TopologyType': ttype, 'Left': left, 'Right': right}

def marking(points, type_='Broken', color='White', topology=()):
    return {'Points': points, 'Type': type_, 'Color': color, 'Topology': list(topology)}

def save(path, d):
    np.savez_compressed(path, arr=np.array(list(d.items()), dtype=object))

# A straight two-way road (road 1: lane -1 drives +x at y=+1.75, lane 1 drives
# -x at y=-1.75), entering a junction at x=100 (road 2 straight on, road 5 a
# right turn towards +y), with lane markings and trigger volumes.
def town():
    return {
        1: {
            -1: [center(line(0, 1.75, 100, 1.75, junction=lambda x, y: x > 99.01), [(2, -1), (5, -1)],
                        'EnterJunction', left=(1, 1)),
                 marking(line(0, 0, 100, 0, flag=False), 'Broken', 'White'),
                 marking(line(0, 3.5, 100, 3.5, flag=False), 'Solid', 'Yellow')],
            1: [center(line(100, -1.75, 0, -1.75), [(9, 1)], 'Normal', left=(1, -1))],
            'Trigger_Volumes': [{'Points': [[95.0, 0.0, 0.0], [95.0, 3.5, 0.0], [99.0, 3.5, 0.0],
                                            [99.0, 0.0, 0.0], [95.0, 0.0, 0.0]],
                                 'Type': 'StopSign', 'ParentActor_Location': [97.0, 5.0, 0.0]}],
        },
        2: {
            -1: [center(line(100, 1.75, 120, 1.75, junction=lambda x, y: True), [(4, -1)], 'Junction')],
            'TriggerVolumes': [{'Points': [[100, 0, 0], [100, 3.5, 0]], 'Type': 'TrafficLight',
                                'ParentActor_Location': [101.0, -2.0, 5.0]}],
        },
        5: {
            -1: [center(arc(100, 11.75, 10.0, -math.pi / 2, 0.0), [(6, -1)], 'Junction')],
        },
    }
)PY";

}  // namespace dmoe::dataset::testmaps
