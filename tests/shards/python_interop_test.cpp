// Opens the shards with nothing but Debian's python3 standard library and
// numpy (tarfile + numpy.load on BytesIO, no project code), recomputes every
// array from the anno json.gz files independently and checks the values, the
// member layout, the npy headers and stats.json (ecosystem.md §1.5/§1.6).
#include <gtest/gtest.h>

#include "shard_fixture.h"

namespace dmoe::shards {
namespace {

constexpr const char* kScript = R"PY(
import gzip, io, json, math, os, sys, tarfile
import numpy as np

out, data, labels = sys.argv[1], sys.argv[2], sys.argv[3]
man = json.load(open(os.path.join(out, "manifest.json")))
stats = json.load(open(os.path.join(out, "stats.json")))
H = man["config"]["horizon"]
EXT = ["boxes.npy", "meta.json", "nav.npy", "rgb_back.jpg", "rgb_back_left.jpg", "rgb_back_right.jpg",
       "rgb_front.jpg", "rgb_front_left.jpg", "rgb_front_prev.jpg", "rgb_front_right.jpg", "state.npy", "traj.npy"]
CAM_ID = {"NULL": 2, "CAM_FRONT_LEFT": 0, "CAM_FRONT_RIGHT": 1, "CAM_BACK": 2, "CAM_BACK_LEFT": 3, "CAM_BACK_RIGHT": 4}
FOLDER = {"rgb_front.jpg": "rgb_front", "rgb_front_left.jpg": "rgb_front_left", "rgb_front_right.jpg": "rgb_front_right",
          "rgb_back.jpg": "rgb_back", "rgb_back_left.jpg": "rgb_back_left", "rgb_back_right.jpg": "rgb_back_right"}

cache = {}
def frame(clip, k):
    if (clip, k) not in cache:
        with gzip.open(os.path.join(data, clip, "anno", "%05d.json.gz" % k), "rt") as f:
            cache[(clip, k)] = json.load(f)
    return cache[(clip, k)]

def psi(theta):  # DriveMoE window.py: theta - pi/2, 0 when NaN/None
    return 0.0 if theta is None or math.isnan(theta) else theta - math.pi / 2

def wrap(a):
    return (a + math.pi) % (2 * math.pi) - math.pi

def to_ego(p, o, ps):
    dx, dy = p[0] - o[0], p[1] - o[1]
    return [math.cos(ps) * dx + math.sin(ps) * dy, -math.sin(ps) * dx + math.cos(ps) * dy]

fams = {k: [] for k in ["speed", "acceleration", "angular_velocity", "theta", "fur_x", "fur_y",
                        "command_far_x", "command_far_y"]}
meta_keys = None
count = 0
shards = sorted(f for f in os.listdir(out) if f.endswith(".tar"))
assert len(shards) == len(man["shards"]), (shards, len(man["shards"]))
for shard in shards:
    order, samples = [], {}
    with tarfile.open(os.path.join(out, shard)) as tf:
        assert tf.getmembers(), shard
        for m in tf:
            assert m.isreg() and m.mode == 0o444 and m.mtime == 0 and m.uid == 0 and m.uname == "dmoe", m.name
            assert not m.name.startswith(("./", "/")) and len(m.name) <= 100, m.name
            head, _, last = m.name.rpartition("/")
            stem, _, ext = last.partition(".")  # WebDataset: key up to the first dot of the last component
            key = head + "/" + stem
            if not order or order[-1] != key:
                assert key not in samples, "members of %s are not contiguous" % key
                order.append(key)
                samples[key] = []
            samples[key].append((ext, tf.extractfile(m).read()))
    assert shard.startswith(("train-", "val-")) and shard[-10:-4].isdigit(), shard
    for key in order:
        exts = [e for e, _ in samples[key]]
        assert exts == EXT, (key, exts)
        d = dict(samples[key])
        for e in ("state.npy", "nav.npy", "traj.npy", "boxes.npy"):
            raw = d[e]
            assert raw[:8] == b"\x93NUMPY\x01\x00", (key, e)
            assert (10 + int.from_bytes(raw[8:10], "little")) % 64 == 0, (key, e)
        arr = {e: np.load(io.BytesIO(d[e]), allow_pickle=False) for e in ("state.npy", "nav.npy", "traj.npy", "boxes.npy")}
        for e, a in arr.items():
            assert a.dtype == np.dtype("<f4"), (key, e, a.dtype)
        state, nav, traj, boxes = arr["state.npy"], arr["nav.npy"], arr["traj.npy"], arr["boxes.npy"]
        assert state.shape == (5, 10) and nav.shape == (2,) and traj.shape == (H, 2), key
        assert boxes.ndim == 3 and boxes.shape[1:] == (H, 6), boxes.shape
        meta = json.loads(d["meta.json"].decode("utf-8"))
        if meta_keys is None:
            meta_keys = list(meta)
        assert list(meta) == meta_keys, key
        clip, t = meta["clip"], meta["frame"]
        assert key == "%s/%05d" % (clip, t), key
        cur = frame(clip, t)
        o = cur["bounding_boxes"][0]["location"][:2]
        ps = psi(cur["theta"])
        exp_traj = [to_ego(frame(clip, t + h)["bounding_boxes"][0]["location"][:2], o, ps) for h in range(H)]
        assert np.allclose(traj, exp_traj, atol=2e-4), (key, traj, exp_traj)
        exp_state = []
        for j in range(5):
            f = frame(clip, max(0, t - 4 + j))
            exp_state.append([f["speed"]] + f["acceleration"] + f["angular_velocity"] +
                             [wrap(psi(f["theta"]) - ps)] + to_ego([f["x_command_far"], f["y_command_far"]], o, ps))
        assert np.allclose(state, exp_state, atol=2e-4), (key, state, exp_state)
        assert np.array_equal(nav, state[4, 8:10]), key
        cams = json.load(open(os.path.join(labels, "camera_labels", clip + ".json")))
        assert meta["camera_label"] == cams[str(t)] and meta["camera_id"] == CAM_ID[cams[str(t)]], key
        scen = json.load(open(os.path.join(labels, "scenario_labels", clip + ".json")))
        assert meta["skills"]["drivemoe7"]["label"] == scen[str(t)], key
        for e, folder in FOLDER.items():
            with open(os.path.join(data, clip, "camera", folder, "%05d.jpg" % t), "rb") as f:
                assert d[e] == f.read(), (key, e)
        with open(os.path.join(data, clip, "camera", "rgb_front", "%05d.jpg" % max(0, t - 1)), "rb") as f:
            assert d["rgb_front_prev.jpg"] == f.read(), key
        if meta["split"] == "train":
            fams["speed"] += list(state[:, 0]); fams["acceleration"] += list(state[:, 1:4].ravel())
            fams["angular_velocity"] += list(state[:, 4:7].ravel()); fams["theta"] += list(state[:, 7])
            fams["command_far_x"] += list(state[:, 8]); fams["command_far_y"] += list(state[:, 9])
            fams["fur_x"] += list(traj[:, 0]); fams["fur_y"] += list(traj[:, 1])
        count += 1

assert count == sum(s["samples"] for s in man["shards"]), count
for fam, vals in fams.items():
    v = np.array(vals, dtype=np.float32)
    p1, p99 = np.percentile(v, 1), np.percentile(v, 99)
    got = stats["b2d_statistics"][fam]
    assert np.isclose(got[0], p1, rtol=1e-5, atol=1e-6) and np.isclose(got[1], p99, rtol=1e-5, atol=1e-6), (fam, got, p1, p99)
    assert stats["families"][fam]["count"] == len(vals), fam
print("OK", count)
)PY";

TEST(PythonInterop, StdlibTarfileAndNumpyReadTheShards) {
  test::TempDir dir;
  const auto b = test::build_synth(dir / "out", "--workers 2");
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto& d = test::SynthDataset::get();
  const auto r = test::run_python(kScript, "'" + (dir / "out").string() + "' '" + d.data().string() + "' '" +
                                               d.labels().string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(r.out, "OK 42\n");
}

}  // namespace
}  // namespace dmoe::shards
