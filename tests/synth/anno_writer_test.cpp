// The anno writer reproduces the on-disk structure of a real Bench2Drive frame:
// the real fixture read with the dataset reader and written back has the same
// keys in the same order, the same types and the same values (Python checks).
#include "dmoe/dataset/anno_writer.h"

#include <gtest/gtest.h>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/dataset/anno_reader.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {

TEST(AnnoWriter, RealFrameRoundTripsWithKeyOrderTypesAndValues) {
  const AnnoFrame f = read_anno_frame(test::real_frame_json());
  const std::string out = write_anno_json(f);
  test::TempDir d;
  write_file_atomic(d / "ours.json", out);
  const std::string py = R"PY(
import json, math, sys
real = json.load(open(sys.argv[1]))
ours = json.load(open(sys.argv[2]))
def cmp(a, b, path):
    assert type(a) is type(b), (path, type(a), type(b), a, b)
    if isinstance(a, dict):
        assert list(a.keys()) == list(b.keys()), (path, list(a.keys()), list(b.keys()))
        for k in a: cmp(a[k], b[k], path + '.' + k)
    elif isinstance(a, list):
        assert len(a) == len(b), (path, len(a), len(b))
        for i, (x, y) in enumerate(zip(a, b)): cmp(x, y, path + '[%d]' % i)
    elif isinstance(a, float):
        assert (math.isnan(a) and math.isnan(b)) or a == b, (path, a, b)
    else:
        assert a == b, (path, a, b)
cmp(real, ours, '')
print('ok')
)PY";
  std::string args = "'";
  args += test::real_frame_json().string();
  args += "' '";
  args += (d / "ours.json").string();
  args += "'";
  const auto r = test::run_python(py, args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "ok\n");
  // And the writer's output reads back to the same frame.
  const AnnoFrame g = parse_anno_frame(out, "ours.json");
  ASSERT_EQ(g.boxes.size(), f.boxes.size());
  EXPECT_EQ(g.sensors.size(), f.sensors.size());
  EXPECT_EQ(g.x, f.x);
  EXPECT_TRUE(std::isnan(g.boxes[2].brake) == std::isnan(f.boxes[2].brake));
}

TEST(AnnoWriter, LightStateStringsAndNumberFormat) {
  EXPECT_EQ(light_state_string(0), "NONE");
  EXPECT_EQ(light_state_string(1), "Position");
  EXPECT_EQ(light_state_string(512), "Special1");
  EXPECT_EQ(light_state_string(1024), "Special2");
  EXPECT_EQ(light_state_string(131), "131");
  EXPECT_EQ(light_state_string(1539), "1539");
  AnnoFrame f;
  BoundingBox ego;
  ego.cls = BoxClass::kEgoVehicle;
  ego.id = "7";
  ego.semantic_tags = {14};
  f.boxes.push_back(ego);
  f.x = 1e6;  // Python: 1000000.0 (C++'s shortest form would be 1e+06)
  f.y = 1e-05;
  f.theta = std::nan("");
  const std::string s = write_anno_json(f);
  EXPECT_EQ(s.rfind("{\"x\":1000000.0,\"y\":1e-05,", 0), 0u) << s.substr(0, 60);
  EXPECT_NE(s.find("\"theta\":NaN"), std::string::npos);
  EXPECT_NE(s.find("\"semantic_tags\":[[14]]"), std::string::npos);
  EXPECT_NE(s.find("\"id\":\"7\""), std::string::npos);
  // The ego must come first.
  AnnoFrame bad;
  bad.boxes.push_back(BoundingBox{});
  EXPECT_THROW(write_anno_json(bad), Error);
}

}  // namespace
}  // namespace dmoe::dataset
