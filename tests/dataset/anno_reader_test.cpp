#include "dmoe/dataset/anno_reader.h"
#include "dmoe/dataset/geometry.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/gzip.h"
#include "test_support.h"

namespace dmoe::dataset {
namespace {
namespace fs = std::filesystem;

// Shell-quoted path (built with append: GCC 12 -Wrestrict misfires on "'" + std::string).
std::string quoted(const fs::path& p) {
  std::string q(1, '\'');
  q.append(p.string());
  q.push_back('\'');
  return q;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

#define EXPECT_SAME(a, b) EXPECT_TRUE(same((a), (b))) << #a " = " << (a) << " vs " << (b)

template <typename M>
void expect_same_matrix(const M& a, const M& b, const std::string& what) {
  for (Eigen::Index r = 0; r < a.rows(); ++r) {
    for (Eigen::Index c = 0; c < a.cols(); ++c) EXPECT_SAME(a(r, c), b(r, c)) << what << " " << r << "," << c;
  }
}

// Field-by-field equality of two frames (NaN == NaN).
void expect_frames_equal(const AnnoFrame& a, const AnnoFrame& b) {
  EXPECT_EQ(a.index, b.index);
  EXPECT_SAME(a.x, b.x);
  EXPECT_SAME(a.y, b.y);
  EXPECT_SAME(a.throttle, b.throttle);
  EXPECT_SAME(a.steer, b.steer);
  EXPECT_SAME(a.brake, b.brake);
  EXPECT_EQ(a.reverse, b.reverse);
  EXPECT_SAME(a.theta, b.theta);
  EXPECT_SAME(a.speed, b.speed);
  EXPECT_SAME(a.x_command_far, b.x_command_far);
  EXPECT_SAME(a.y_command_far, b.y_command_far);
  EXPECT_EQ(a.command_far, b.command_far);
  EXPECT_SAME(a.x_command_near, b.x_command_near);
  EXPECT_SAME(a.y_command_near, b.y_command_near);
  EXPECT_EQ(a.command_near, b.command_near);
  EXPECT_EQ(a.should_brake, b.should_brake);
  EXPECT_SAME(a.x_target, b.x_target);
  EXPECT_SAME(a.y_target, b.y_target);
  EXPECT_EQ(a.next_command, b.next_command);
  EXPECT_SAME(a.weather.cloudiness, b.weather.cloudiness);
  EXPECT_SAME(a.weather.fog_falloff, b.weather.fog_falloff);
  EXPECT_SAME(a.weather.sun_altitude_angle, b.weather.sun_altitude_angle);
  expect_same_matrix(a.acceleration, b.acceleration, "acceleration");
  expect_same_matrix(a.angular_velocity, b.angular_velocity, "angular_velocity");
  EXPECT_EQ(a.only_ap_brake, b.only_ap_brake);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (std::size_t i = 0; i < a.boxes.size(); ++i) {
    SCOPED_TRACE("box " + std::to_string(i));
    const BoundingBox& x = a.boxes[i];
    const BoundingBox& y = b.boxes[i];
    EXPECT_EQ(x.cls, y.cls);
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.type_id, y.type_id);
    EXPECT_EQ(x.state, y.state);
    EXPECT_EQ(x.base_type, y.base_type);
    EXPECT_EQ(x.color, y.color);
    expect_same_matrix(x.location, y.location, "location");
    expect_same_matrix(x.rotation, y.rotation, "rotation");
    expect_same_matrix(x.bbx_loc, y.bbx_loc, "bbx_loc");
    expect_same_matrix(x.center, y.center, "center");
    expect_same_matrix(x.extent, y.extent, "extent");
    ASSERT_EQ(x.world_cord.size(), y.world_cord.size());
    for (std::size_t k = 0; k < x.world_cord.size(); ++k) expect_same_matrix(x.world_cord[k], y.world_cord[k], "cord");
    EXPECT_EQ(x.semantic_tags, y.semantic_tags);
    EXPECT_SAME(x.speed, y.speed);
    EXPECT_SAME(x.brake, y.brake);
    EXPECT_SAME(x.distance, y.distance);
    EXPECT_EQ(x.num_points, y.num_points);
    EXPECT_EQ(x.light_state, y.light_state);
    EXPECT_EQ(x.road_id, y.road_id);
    EXPECT_EQ(x.lane_id, y.lane_id);
    EXPECT_EQ(x.section_id, y.section_id);
    EXPECT_EQ(x.has_world2local, y.has_world2local);
    expect_same_matrix(x.world2local, y.world2local, "world2local");
    EXPECT_EQ(x.gender, y.gender);
    EXPECT_EQ(x.age, y.age);
    ASSERT_EQ(x.bone.size(), y.bone.size());
    EXPECT_EQ(x.affects_ego, y.affects_ego);
    EXPECT_EQ(x.light, y.light);
    EXPECT_EQ(x.has_trigger_volume, y.has_trigger_volume);
    expect_same_matrix(x.trigger_volume_location, y.trigger_volume_location, "tv_location");
    expect_same_matrix(x.trigger_volume_rotation, y.trigger_volume_rotation, "tv_rotation");
    expect_same_matrix(x.trigger_volume_extent, y.trigger_volume_extent, "tv_extent");
  }
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t i = 0; i < a.sensors.size(); ++i) {
    SCOPED_TRACE(a.sensors[i].name);
    EXPECT_EQ(a.sensors[i].name, b.sensors[i].name);
    EXPECT_EQ(a.sensors[i].kind, b.sensors[i].kind);
    expect_same_matrix(a.sensors[i].location, b.sensors[i].location, "location");
    expect_same_matrix(a.sensors[i].rotation, b.sensors[i].rotation, "rotation");
    expect_same_matrix(a.sensors[i].world2sensor, b.sensors[i].world2sensor, "world2sensor");
    expect_same_matrix(a.sensors[i].sensor2ego, b.sensors[i].sensor2ego, "sensor2ego");
    expect_same_matrix(a.sensors[i].intrinsic, b.sensors[i].intrinsic, "intrinsic");
    EXPECT_SAME(a.sensors[i].fov, b.sensors[i].fov);
    EXPECT_EQ(a.sensors[i].image_width, b.sensors[i].image_width);
    EXPECT_EQ(a.sensors[i].image_height, b.sensors[i].image_height);
  }
}

const AnnoFrame& real_frame() {
  static const AnnoFrame f = read_anno_frame(test::real_frame_json());
  return f;
}

TEST(AnnoReaderTest, TopLevelFieldsOfTheRealFrame) {
  const AnnoFrame& f = real_frame();
  EXPECT_EQ(f.index, 93);
  EXPECT_EQ(f.source, test::real_frame_json().string());
  EXPECT_EQ(f.x, 95.64489316993561);
  EXPECT_EQ(f.y, 193.34948663956658);
  EXPECT_EQ(f.throttle, 0.699999988079071);
  EXPECT_EQ(f.steer, -0.5);
  EXPECT_EQ(f.brake, 0.0);
  EXPECT_FALSE(f.reverse);
  EXPECT_EQ(f.theta, 4.469222545623779);
  EXPECT_EQ(f.speed, 2.018144441023043);
  EXPECT_EQ(f.x_command_far, 41.65127182006836);
  EXPECT_EQ(f.y_command_far, 193.42712402242677);
  EXPECT_EQ(f.command_far, Command::kLaneFollow);
  EXPECT_EQ(f.x_command_near, 90.65111541748047);
  EXPECT_EQ(f.y_command_near, 193.30487060539932);
  EXPECT_EQ(f.command_near, Command::kLaneFollow);
  EXPECT_TRUE(f.should_brake);
  EXPECT_EQ(f.x_target, 41.65127182006836);
  EXPECT_EQ(f.y_target, 193.42712402242677);
  EXPECT_EQ(f.next_command, Command::kLaneFollow);
  EXPECT_TRUE(f.only_ap_brake);
  // weather == preset 25 of weather.xml (§1.2).
  EXPECT_EQ(f.weather.cloudiness, 100.0);
  EXPECT_EQ(f.weather.precipitation, 100.0);
  EXPECT_EQ(f.weather.precipitation_deposits, 90.0);
  EXPECT_EQ(f.weather.wind_intensity, 100.0);
  EXPECT_EQ(f.weather.sun_azimuth_angle, -1.0);
  EXPECT_EQ(f.weather.sun_altitude_angle, -90.0);
  EXPECT_EQ(f.weather.fog_density, 100.0);
  EXPECT_EQ(f.weather.fog_distance, 0.0);
  EXPECT_EQ(f.weather.wetness, 100.0);
  EXPECT_EQ(f.weather.fog_falloff, 0.0);
  EXPECT_EQ(f.acceleration, Vec3(2.236891508102417, -0.6087071299552917, 9.77698040008545));
  EXPECT_EQ(f.angular_velocity, Vec3(-0.012590955942869186, -0.0006307855364866555, -0.39297494292259216));
  // Heading check of §2.1: CARLA yaw = degrees(theta) - 90.
  EXPECT_NEAR(f.theta * 180.0 / M_PI - 90.0, f.ego().rotation.z(), 1e-3);
}

TEST(AnnoReaderTest, BoxesOfTheRealFrame) {
  const AnnoFrame& f = real_frame();
  ASSERT_EQ(f.boxes.size(), 22u);
  int counts[5] = {};
  for (const BoundingBox& b : f.boxes) ++counts[static_cast<int>(b.cls)];
  EXPECT_EQ(counts[static_cast<int>(BoxClass::kEgoVehicle)], 1);
  EXPECT_EQ(counts[static_cast<int>(BoxClass::kVehicle)], 17);
  EXPECT_EQ(counts[static_cast<int>(BoxClass::kWalker)], 0);
  EXPECT_EQ(counts[static_cast<int>(BoxClass::kTrafficLight)], 1);
  EXPECT_EQ(counts[static_cast<int>(BoxClass::kTrafficSign)], 3);

  const BoundingBox& e = f.ego();
  EXPECT_EQ(e.cls, BoxClass::kEgoVehicle);
  EXPECT_EQ(e.id, "109");
  EXPECT_EQ(e.type_id, "vehicle.lincoln.mkz_2020");
  EXPECT_EQ(e.base_type, "car");
  EXPECT_EQ(e.color, "0,0,0");
  EXPECT_EQ(e.state, "");
  EXPECT_EQ(e.location, Vec3(94.33071899414062, 193.85667419433594, 1.1712294816970825));
  EXPECT_EQ(e.rotation, Vec3(-1.0306072235107422, 0.6965427398681641, 166.0675506591797));
  EXPECT_EQ(e.bbx_loc, Vec3(-0.006289815530180931, 6.351376669044839e-06, 0.748845100402832));
  EXPECT_EQ(e.center, Vec3(94.3215560913086, 193.8495635986328, 1.9200111627578735));
  EXPECT_EQ(e.extent, Vec3(2.44619083404541, 0.9183566570281982, 0.7451388239860535));
  ASSERT_EQ(e.world_cord.size(), 8u);
  EXPECT_EQ(e.world_cord[0], Vec3(91.71161651611328, 193.54156494140625, 2.609813690185547));
  EXPECT_EQ(e.world_cord[7], Vec3(96.9314956665039, 194.1575469970703, 1.2302087545394897));
  EXPECT_EQ(e.semantic_tags, std::vector<int>{14});  // nested [[14]] on disk
  EXPECT_EQ(e.speed, 2.018144441023043);
  EXPECT_EQ(e.brake, 0.0);
  EXPECT_EQ(e.road_id, 67);
  EXPECT_EQ(e.lane_id, -2);
  EXPECT_EQ(e.section_id, 0);
  EXPECT_EQ(e.num_points, -1);  // not written for the ego
  ASSERT_TRUE(e.has_world2local);
  EXPECT_EQ(e.world2local(0, 0), -0.9704232811927795);
  EXPECT_EQ(e.world2local(0, 3), 44.89297103881836);
  EXPECT_EQ(e.world2local(1, 3), 210.8550262451172);
  EXPECT_EQ(e.world2local(2, 2), 0.9997643232345581);
  EXPECT_EQ(e.world2local.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  // world2ego maps the ego location to about the origin (float32 noise).
  EXPECT_LT((e.world2local * Eigen::Vector4d(e.location.x(), e.location.y(), e.location.z(), 1.0)).head<3>().norm(), 1e-3);

  // The first dynamic vehicle.
  const BoundingBox& v1 = f.boxes[1];
  EXPECT_EQ(v1.cls, BoxClass::kVehicle);
  EXPECT_EQ(v1.state, "dynamic");
  EXPECT_FALSE(v1.is_static_vehicle());
  EXPECT_EQ(v1.id, "162");
  EXPECT_EQ(v1.color, "0,0,0");
  EXPECT_EQ(v1.base_type, "car");
  EXPECT_EQ(v1.num_points, 3);
  EXPECT_EQ(v1.distance, 66.2852102785756);
  EXPECT_EQ(v1.speed, 5.521849027349719);
  EXPECT_EQ(v1.light_state, "131");
  EXPECT_EQ(v1.light_mask(), light_bits::kPosition | light_bits::kLowBeam | light_bits::kFog);
  EXPECT_EQ(v1.lane_id, 3);
  EXPECT_EQ(v1.semantic_tags, std::vector<int>{14});

  // The NaN brake (Python wrote NaN).
  const BoundingBox& v10 = f.boxes[10];
  EXPECT_EQ(v10.id, "152");
  EXPECT_EQ(v10.type_id, "vehicle.nissan.patrol_2021");
  EXPECT_TRUE(std::isnan(v10.brake));
  EXPECT_EQ(v10.speed, 1.5763499692950268e-05);
  EXPECT_EQ(v10.num_points, 0);

  // The police car of the Accident scenario: sirens on.
  const BoundingBox& police = f.boxes[16];
  EXPECT_EQ(police.id, "111");
  EXPECT_EQ(police.type_id, "vehicle.dodge.charger_police_2020");
  EXPECT_TRUE(is_emergency_vehicle(police.type_id));
  EXPECT_EQ(police.light_state, "1539");
  EXPECT_EQ(police.light_mask(), 1539u);
  EXPECT_TRUE(police.light_mask() & light_bits::kSpecial1);
  EXPECT_TRUE(police.light_mask() & light_bits::kSpecial2);
  EXPECT_EQ(police.num_points, 752);
  EXPECT_EQ(police.distance, 7.334910039892744);
  EXPECT_EQ(police.speed, 0.0);
  EXPECT_EQ(police.world2local(1, 3), 192.48129272460938);
  EXPECT_EQ(police.location, Vec3(87.17088317871094, 192.263671875, 1.0173301696777344));
  EXPECT_EQ(f.boxes[14].light_state, "NONE");
  EXPECT_EQ(f.boxes[14].light_mask(), 0u);
  EXPECT_EQ(f.boxes[8].light_state, "139");
  EXPECT_TRUE(f.boxes[8].light_mask() & light_bits::kBrake);
  EXPECT_EQ(f.boxes[8].brake, 1.0);

  // The traffic light: int state, no world2X, no world_cord.
  const BoundingBox& tl = f.boxes[18];
  EXPECT_EQ(tl.cls, BoxClass::kTrafficLight);
  EXPECT_EQ(tl.id, "76");
  EXPECT_EQ(tl.type_id, "traffic.traffic_light");
  ASSERT_TRUE(tl.light.has_value());
  EXPECT_EQ(*tl.light, TrafficLightState::kRed);
  EXPECT_FALSE(tl.affects_ego);
  EXPECT_FALSE(tl.has_world2local);
  EXPECT_TRUE(tl.world_cord.empty());
  EXPECT_EQ(tl.semantic_tags, (std::vector<int>{6, 7}));
  EXPECT_EQ(tl.distance, 94.78827221972655);
  EXPECT_EQ(tl.location, Vec3(14.735962867736816, 137.09429931640625, 6.081000804901123));
  EXPECT_EQ(tl.extent, Vec3(0.18995727598667145, 0.1385839879512787, 0.43546751141548157));
  ASSERT_TRUE(tl.has_trigger_volume);
  EXPECT_EQ(tl.trigger_volume_location, Vec3(-20.22938346862793, 134.77000427246094, 1.100000023841858));
  EXPECT_EQ(tl.trigger_volume_rotation, Vec3(0.0, 0.0, 89.99993133544922));
  EXPECT_EQ(tl.trigger_volume_extent, Vec3(1.0, 0.5, 1.0));
  EXPECT_EQ(tl.road_id, 222);
  EXPECT_EQ(tl.lane_id, 1);

  // A speed-limit sign (trigger volume, no bbx_loc) and a warning prop (world_cord, no trigger).
  const BoundingBox& sign = f.boxes[19];
  EXPECT_EQ(sign.cls, BoxClass::kTrafficSign);
  EXPECT_EQ(sign.type_id, "traffic.speed_limit.30");
  EXPECT_TRUE(sign.has_trigger_volume);
  EXPECT_EQ(sign.trigger_volume_rotation, Vec3(0.0, 0.0, 270.0592041015625));
  EXPECT_EQ(sign.trigger_volume_extent, Vec3(3.1432440280914307, 0.3199999928474426, 0.6984608769416809));
  EXPECT_EQ(sign.bbx_loc, Vec3::Zero());
  EXPECT_TRUE(sign.world_cord.empty());
  EXPECT_TRUE(sign.has_world2local);
  EXPECT_EQ(sign.world2local.row(3), Eigen::RowVector4d(0, 0, 0, 1));
  EXPECT_EQ(f.boxes[20].type_id, "traffic.speed_limit.60");
  const BoundingBox& prop = f.boxes[21];
  EXPECT_EQ(prop.id, "110");
  EXPECT_EQ(prop.type_id, "static.prop.warningaccident");
  EXPECT_FALSE(prop.has_trigger_volume);
  EXPECT_TRUE(prop.semantic_tags.empty());
  EXPECT_EQ(prop.bbx_loc, Vec3(-8.372067895834334e-06, 0.006584795657545328, 0.9293763041496277));
  ASSERT_EQ(prop.world_cord.size(), 8u);
  EXPECT_EQ(prop.world_cord[0], Vec3(131.84165954589844, 188.58531188964844, 4.028969764709473));
  EXPECT_EQ(prop.world2local(0, 3), 189.48240661621094);
  EXPECT_EQ(prop.distance, 37.13045839761925);
}

TEST(AnnoReaderTest, SensorsOfTheRealFrame) {
  const AnnoFrame& f = real_frame();
  ASSERT_EQ(f.sensors.size(), 13u);
  const char* names[] = {"CAM_FRONT",   "CAM_FRONT_LEFT",    "CAM_FRONT_RIGHT", "CAM_BACK",
                         "CAM_BACK_LEFT", "CAM_BACK_RIGHT",  "TOP_DOWN",        "RADAR_FRONT",
                         "RADAR_FRONT_LEFT", "RADAR_FRONT_RIGHT", "RADAR_BACK_LEFT", "RADAR_BACK_RIGHT",
                         "LIDAR_TOP"};
  for (std::size_t i = 0; i < 13; ++i) EXPECT_EQ(f.sensors[i].name, names[i]);
  for (std::size_t i = 0; i < 7; ++i) {
    EXPECT_EQ(f.sensors[i].kind, SensorKind::kCamera);
    EXPECT_EQ(f.sensors[i].image_width, 1600);
    EXPECT_EQ(f.sensors[i].image_height, 900);
  }
  for (std::size_t i = 7; i < 12; ++i) EXPECT_EQ(f.sensors[i].kind, SensorKind::kRadar);
  EXPECT_EQ(f.sensors[12].kind, SensorKind::kLidar);

  const Sensor* front = f.find_sensor("CAM_FRONT");
  ASSERT_NE(front, nullptr);
  EXPECT_EQ(front->fov, 70.0);
  EXPECT_EQ(front->intrinsic(0, 0), 1142.5184053936916);
  EXPECT_EQ(front->intrinsic(1, 1), 1142.5184053936916);
  EXPECT_EQ(front->intrinsic(0, 2), 800.0);
  EXPECT_EQ(front->intrinsic(1, 2), 450.0);
  EXPECT_EQ(front->intrinsic(2, 2), 1.0);
  EXPECT_EQ(front->intrinsic(1, 0), 0.0);
  // K from the fov (§2.1): fx = W / (2 tan(fov/2)).
  EXPECT_NEAR(front->intrinsic(0, 0), 1600.0 / (2.0 * std::tan(70.0 * M_PI / 360.0)), 1e-9);
  Mat4 cam2ego;
  cam2ego << 1.0, 0.0, -0.0, 0.8, 0.0, 1.0, 0.0, 0.0, 0.0, -0.0, 1.0, 1.6, 0.0, 0.0, 0.0, 1.0;
  EXPECT_EQ(front->sensor2ego, cam2ego);
  EXPECT_EQ(front->world2sensor(0, 3), 44.09297180175781);
  EXPECT_EQ(front->world2sensor(2, 3), 0.5996365547180176);
  EXPECT_EQ(front->world2sensor(1, 0), -0.24054771661758423);
  EXPECT_EQ(front->location, Vec3(93.52176666259766, 194.03732299804688, 2.7564632892608643));
  // inv(cam2ego) * world2ego == world2cam to float32 noise (§2.1).
  const Mat4 w2c = front->sensor2ego.inverse() * f.ego().world2local;
  EXPECT_LT((w2c - front->world2sensor).cwiseAbs().maxCoeff(), 2e-4);

  const Sensor* back = f.find_sensor("CAM_BACK");
  ASSERT_NE(back, nullptr);
  EXPECT_EQ(back->fov, 110.0);
  EXPECT_EQ(back->intrinsic(0, 0), 560.1660305677678);

  const Sensor* lidar = f.find_sensor("LIDAR_TOP");
  ASSERT_NE(lidar, nullptr);
  EXPECT_EQ(lidar->sensor2ego(0, 3), -0.39);
  EXPECT_EQ(lidar->sensor2ego(2, 3), 1.84);
  EXPECT_EQ(lidar->location, Vec3(94.67167663574219, 193.74903869628906, 3.017810583114624));
  EXPECT_EQ(lidar->intrinsic, Mat3::Identity());  // cameras only

  const Sensor* rbr = f.find_sensor("RADAR_BACK_RIGHT");
  ASSERT_NE(rbr, nullptr);
  EXPECT_EQ(rbr->sensor2ego(0, 0), 6.123233995736766e-17);
  EXPECT_EQ(rbr->sensor2ego(1, 0), -1.0);  // yaw -90: the documented bug (§3)
  EXPECT_EQ(rbr->sensor2ego(1, 3), 0.67);
  EXPECT_EQ(f.find_sensor("GNSS"), nullptr);
}

TEST(AnnoReaderTest, GzippedCopyReadsTheSame) {
  test::TempDir dir;
  const std::string text = read_file(test::real_frame_json());
  write_file_atomic(dir / "00093.json.gz", gzip_compress(text, 9));
  // And a copy written the way Bench2Drive writes them: Python gzip.open (FNAME, mtime).
  const auto py = test::run_python(
      "import gzip,shutil,sys\n"
      "with open(sys.argv[1],'rb') as i, gzip.open(sys.argv[2],'wb') as o: shutil.copyfileobj(i,o)\n",
      quoted(test::real_frame_json()) + ' ' + quoted(dir / "00094.json.gz"));
  ASSERT_EQ(py.exit_code, 0) << py.err;

  const AnnoFrame ours = read_anno_frame(dir / "00093.json.gz");
  EXPECT_EQ(ours.index, 93);
  EXPECT_EQ(ours.source, (dir / "00093.json.gz").string());
  expect_frames_equal(ours, real_frame());

  AnnoReader reader;
  AnnoFrame py_frame = reader.read(dir / "00094.json.gz");
  EXPECT_EQ(py_frame.index, 94);
  py_frame.index = 93;
  expect_frames_equal(py_frame, real_frame());
  // The reader is reusable: plain, gzip, plain again, and into a reused frame.
  expect_frames_equal(reader.read(test::real_frame_json()), real_frame());
  AnnoFrame reused = reader.read(dir / "00093.json.gz");
  reader.read_into(test::real_frame_json(), reused);
  expect_frames_equal(reused, real_frame());
  // parse_anno_frame on text.
  expect_frames_equal(parse_anno_frame(text, "mem", 93), real_frame());
}

TEST(AnnoReaderTest, IndexFromFileName) {
  EXPECT_EQ(anno_index_from_filename("00093.json.gz"), 93);
  EXPECT_EQ(anno_index_from_filename("00000.json"), 0);
  EXPECT_EQ(anno_index_from_filename("123456.json"), 123456);
  EXPECT_EQ(anno_index_from_filename("frame.json"), -1);
  EXPECT_EQ(anno_index_from_filename("-0001.json"), -1);
  EXPECT_EQ(anno_index_from_filename("00093.npz"), -1);
  EXPECT_EQ(anno_index_from_filename(".json"), -1);
  EXPECT_EQ(anno_index_from_filename("1234567890.json"), -1);
}

TEST(AnnoReaderTest, Helpers) {
  EXPECT_STREQ(command_name(Command::kLaneFollow), "LANEFOLLOW");
  EXPECT_STREQ(command_name(Command::kChangeLaneLeft), "CHANGELANELEFT");
  EXPECT_STREQ(command_name(Command::kVoid), "VOID");
  EXPECT_EQ(command_from_int(4), Command::kLaneFollow);
  EXPECT_EQ(command_from_int(-1), Command::kVoid);
  EXPECT_EQ(command_from_int(6), Command::kChangeLaneRight);
  EXPECT_FALSE(command_from_int(0).has_value());
  EXPECT_FALSE(command_from_int(7).has_value());
  EXPECT_STREQ(box_class_name(BoxClass::kTrafficSign), "traffic_sign");
  EXPECT_STREQ(box_class_name(BoxClass::kEgoVehicle), "ego_vehicle");
  EXPECT_STREQ(traffic_light_state_name(TrafficLightState::kGreen), "Green");
  BoundingBox b;
  for (const auto& [s, m] : std::vector<std::pair<std::string, std::uint32_t>>{
           {"NONE", 0}, {"Position", 1}, {"Special1", 512}, {"None", 0}, {"", 0}, {"1539", 1539}, {"12x", 0},
           {"All", 0xFFFFFFFFu}, {"99999999999", 0}}) {
    b.light_state = s;
    EXPECT_EQ(b.light_mask(), m) << s;
  }
  EXPECT_TRUE(is_emergency_vehicle("vehicle.ford.ambulance"));
  EXPECT_TRUE(is_emergency_vehicle("vehicle.carlamotors.firetruck"));
  EXPECT_FALSE(is_emergency_vehicle("vehicle.lincoln.mkz_2020"));
}

TEST(AnnoReaderTest, JsonSummary) {
  const nlohmann::ordered_json j = json_summary(real_frame());
  EXPECT_EQ(j["kind"], "anno_frame");
  EXPECT_EQ(j["index"], 93);
  EXPECT_EQ(j["ego"]["x"], 95.64489316993561);
  EXPECT_EQ(j["ego"]["speed"], 2.018144441023043);
  EXPECT_EQ(j["ego"]["rotation_pitch_roll_yaw"][2], 166.0675506591797);
  EXPECT_EQ(j["commands"]["far"]["name"], "LANEFOLLOW");
  EXPECT_EQ(j["commands"]["near"]["command"], 4);
  EXPECT_EQ(j["control"]["steer"], -0.5);
  EXPECT_EQ(j["boxes"]["total"], 22);
  EXPECT_EQ(j["boxes"]["by_class"]["vehicle"], 17);
  EXPECT_EQ(j["boxes"]["by_class"]["traffic_sign"], 3);
  EXPECT_EQ(j["boxes"]["by_class"]["walker"], 0);
  EXPECT_EQ(j["boxes"]["vehicles_with_nan_brake"], 1);
  ASSERT_EQ(j["emergency_vehicles"].size(), 1u);
  EXPECT_EQ(j["emergency_vehicles"][0]["id"], "111");
  EXPECT_EQ(j["emergency_vehicles"][0]["sirens"], true);
  EXPECT_EQ(j["traffic_lights"][0]["state"], "Red");
  ASSERT_EQ(j["sensors"].size(), 13u);
  EXPECT_EQ(j["sensors"][0]["name"], "CAM_FRONT");
  EXPECT_EQ(j["sensors"][0]["image_size"][0], 1600);
  EXPECT_EQ(j["sensors"][12]["kind"], "lidar");
  // Valid JSON text (NaN-free: nlohmann writes NaN as null).
  EXPECT_TRUE(nlohmann::json::parse(j.dump()).is_object());
}

// ------------------------------------------------------------ bad inputs

Error read_error(const fs::path& p) {
  try {
    read_anno_frame(p);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error for " << p;
  return Error(ExitCode::kOk, "", "", "");
}

void expect_data_error(const fs::path& p, const std::string& field, const std::string& msg_part) {
  SCOPED_TRACE(p.string() + " / " + field);
  const Error e = read_error(p);
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_EQ(static_cast<int>(e.code()), 65);
  EXPECT_EQ(e.file(), p.string());
  EXPECT_EQ(e.field(), field);
  EXPECT_NE(e.message().find(msg_part), std::string::npos) << e.what();
  const std::string what = e.what();
  EXPECT_NE(what.find(p.string()), std::string::npos) << what;
  EXPECT_NE(what.find(field), std::string::npos) << what;
}

TEST(AnnoReaderTest, TruncatedGzipIsDataError) {
  test::TempDir dir;
  const std::string gz = gzip_compress(read_file(test::real_frame_json()), 9);
  write_file_atomic(dir / "00093.json.gz", gz.substr(0, gz.size() / 2));
  expect_data_error(dir / "00093.json.gz", "gzip", "truncated");
  write_file_atomic(dir / "00094.json.gz", gz.substr(0, gz.size() - 4));
  expect_data_error(dir / "00094.json.gz", "gzip", "corrupt or truncated");
}

TEST(AnnoReaderTest, InvalidJsonIsDataError) {
  test::TempDir dir;
  std::string text = read_file(test::real_frame_json());
  std::string trailing = text;
  trailing.insert(trailing.find("\"reverse\": false") + 16, ",,");
  write_file_atomic(dir / "00001.json", trailing);
  expect_data_error(dir / "00001.json", "line 7 column 22", "unexpected character ','");
  write_file_atomic(dir / "00002.json", text.substr(0, text.size() / 2));
  const Error e = read_error(dir / "00002.json");
  EXPECT_EQ(e.code(), ExitCode::kDataErr);
  EXPECT_NE(e.field().find("line "), std::string::npos);
  // Gzipped invalid JSON: the message names the .gz file.
  write_file_atomic(dir / "00003.json.gz", gzip_compress(trailing));
  expect_data_error(dir / "00003.json.gz", "line 7 column 22", "unexpected character ','");
  // Missing file.
  try {
    read_anno_frame(dir / "99999.json.gz");
    FAIL();
  } catch (const Error& err) {
    EXPECT_EQ(err.code(), ExitCode::kNoInput);
  }
}

struct Mutation {
  std::string python;  // edits `d` (the parsed real frame)
  std::string field;   // expected Error::field()
  std::string message; // expected part of Error::message()
};

// Writes one mutated copy of the real frame per statement (Python json.dump, indent=4).
std::vector<fs::path> write_mutations(const test::TempDir& dir, const std::vector<std::string>& statements) {
  std::string script = "import json,sys,copy\nsrc=json.load(open(sys.argv[1]))\nout=sys.argv[2]\n";
  std::vector<fs::path> paths;
  for (std::size_t i = 0; i < statements.size(); ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "%05zu.json", i);
    paths.push_back(dir / name);
    script += "d=copy.deepcopy(src)\n" + statements[i] + "\njson.dump(d, open(out+'/" + name + "','w'), indent=4)\n";
  }
  const auto py = test::run_python(script, quoted(test::real_frame_json()) + ' ' + quoted(dir.path()));
  EXPECT_EQ(py.exit_code, 0) << py.err;
  return paths;
}

TEST(AnnoReaderTest, WrongTypesAndMissingKeysNameTheField) {
  const std::vector<Mutation> cases = {
      {"d['bounding_boxes'][3]['extent']='big'", "bounding_boxes[3].extent", "expected an array of 3 numbers, got the string \"big\""},
      {"d['bounding_boxes'][3]['extent']=[1,2]", "bounding_boxes[3].extent", "got an array of 2 elements"},
      {"d['bounding_boxes'][3]['extent'][1]='x'", "bounding_boxes[3].extent", "element 1: expected a number"},
      {"del d['bounding_boxes'][5]['world2vehicle']", "bounding_boxes[5].world2vehicle", "missing required field (class vehicle)"},
      {"del d['bounding_boxes'][0]['world2ego']", "bounding_boxes[0].world2ego", "missing required field (class ego_vehicle)"},
      {"del d['bounding_boxes'][2]['color']", "bounding_boxes[2].color", "missing required field"},
      {"del d['bounding_boxes'][18]['trigger_volume_extent']", "bounding_boxes[18].trigger_volume_extent", "missing"},
      {"del d['bounding_boxes'][19]['trigger_volume_extent']", "bounding_boxes[19].trigger_volume_extent", "missing"},
      {"del d['bounding_boxes'][21]['world2sign']", "bounding_boxes[21].world2sign", "missing"},
      {"d['bounding_boxes'][4]['world_cord']=d['bounding_boxes'][4]['world_cord'][:7]", "bounding_boxes[4].world_cord", "8 [x, y, z] corners"},
      {"d['bounding_boxes'][4]['world_cord'][2]=[1,2,'z']", "bounding_boxes[4].world_cord", "corner 2 element 2"},
      {"d['bounding_boxes'][6]['world2vehicle'][2]=[1,2,3]", "bounding_boxes[6].world2vehicle", "row 2"},
      {"d['bounding_boxes'][2]['id']=162", "bounding_boxes[2].id", "expected a string, got a number"},
      {"d['bounding_boxes'][2]['class']='bus'", "bounding_boxes[2].class", "unknown class \"bus\""},
      {"del d['bounding_boxes'][2]['class']", "bounding_boxes[2].class", "missing required field"},
      {"d['bounding_boxes'][2]['state']='parked'", "bounding_boxes[2].state", "\"dynamic\" or \"static\""},
      {"d['bounding_boxes'][18]['state']='Red'", "bounding_boxes[18].state", "expected an integer"},
      {"d['bounding_boxes'][18]['state']=7", "bounding_boxes[18].state", "not in 0..4"},
      {"d['bounding_boxes'][18]['affects_ego']=0", "bounding_boxes[18].affects_ego", "expected true or false"},
      {"d['bounding_boxes'][7]['num_points']=3.5", "bounding_boxes[7].num_points", "expected an integer"},
      {"d['bounding_boxes'][7]['road_id']='67'", "bounding_boxes[7].road_id", "expected an integer"},
      {"d['bounding_boxes'][0]['semantic_tags']=[['x']]", "bounding_boxes[0].semantic_tags", "element 0: expected an integer tag"},
      {"d['bounding_boxes'][0],d['bounding_boxes'][1]=d['bounding_boxes'][1],d['bounding_boxes'][0]", "bounding_boxes[0].class", "must be the ego_vehicle"},
      {"d['bounding_boxes'].append(d['bounding_boxes'][0])", "bounding_boxes[22].class", "a second ego_vehicle"},
      {"d['bounding_boxes']=[]", "bounding_boxes", "empty"},
      {"d['bounding_boxes']={}", "bounding_boxes", "expected an array, got an object"},
      {"d['bounding_boxes'][3]=[1]", "bounding_boxes[3]", "expected an object"},
      {"del d['sensors']['CAM_FRONT']['world2cam']", "sensors.CAM_FRONT.world2cam", "missing required field"},
      {"d['sensors']['CAM_BACK']['intrinsic'][1]=[0,1]", "sensors.CAM_BACK.intrinsic", "row 1"},
      {"d['sensors']['CAM_FRONT']['image_size_x']=1600.0", "sensors.CAM_FRONT.image_size_x", "expected an integer"},
      {"d['sensors']['CAM_FRONT']['fov']='70'", "sensors.CAM_FRONT.fov", "expected a number"},
      {"del d['sensors']['RADAR_FRONT']['radar2ego']", "sensors.RADAR_FRONT.radar2ego", "missing"},
      {"d['sensors']['LIDAR_TOP']['world2lidar']=None", "sensors.LIDAR_TOP.world2lidar", "got null"},
      {"d['sensors']['TOP_DOWN']['rotation']=[0,0]", "sensors.TOP_DOWN.rotation", "an array of 3 numbers"},
      {"d['sensors']=[]", "sensors", "expected an object"},
      {"del d['theta']", "theta", "missing required field"},
      {"d['reverse']=0", "reverse", "expected true or false, got a number"},
      {"d['command_far']=9", "command_far", "unknown RoadOption value 9"},
      {"d['next_command']=4.0", "next_command", "expected an integer"},
      {"d['x']='95.6'", "x", "expected a number, got the string"},
      {"d['weather']['fog_density']='dense'", "weather.fog_density", "expected a number"},
      {"del d['weather']['wetness']", "weather.wetness", "missing"},
      {"d['acceleration']=[1,2,3,4]", "acceleration", "an array of 3 numbers"},
      {"del d['only_ap_brake']", "only_ap_brake", "missing"},
      {"d=[d]", "", "a JSON object at the top level, got an array"},
  };
  test::TempDir dir;
  std::vector<std::string> statements;
  for (const Mutation& m : cases) statements.push_back(m.python);
  const std::vector<fs::path> paths = write_mutations(dir, statements);
  ASSERT_EQ(paths.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].python);
    expect_data_error(paths[i], cases[i].field, cases[i].message);
  }
}

TEST(AnnoReaderTest, LenientWhereTheFormatAllows) {
  const std::vector<std::string> statements = {
      // 0: None (null) floats read as NaN; NaN literals too.
      "d['speed']=None; d['theta']=float('nan'); d['bounding_boxes'][1]['speed']=None; d['weather']['fog_density']=None",
      // 1: unknown extra fields and sensors are ignored.
      "d['extra']={'a':[1,2,{'b':None}]}; d['bounding_boxes'][1]['extra']=[1]; d['sensors']['CAM_FRONT']['extra']='x';"
      " d['sensors']['GNSS']={'x':1}",
      // 2: a static (parked) vehicle without color/base_type.
      "b=d['bounding_boxes'][2]; b['state']='static'; del b['color']; del b['base_type'];"
      " b['type_id']='/Game/Carla/Static/Car/4Wheeled/ParkedVehicles/Lincoln/SM_LincolnParked.SM_LincolnParked'",
      // 3: a walker (keys of §2.3) with two bones; integer coordinates are fine.
      "w={'class':'walker','id':'300','location':[1,2,3],'rotation':[0,0,90],'bbx_loc':[0,0,0],'center':[1,2,3.9],"
      "'extent':[0.2,0.2,0.9],'world_cord':[[1,2,3]]*8,'semantic_tags':[12],'type_id':'walker.pedestrian.0001',"
      "'gender':'female','age':'adult','num_points':5,'distance':12.5,'speed':0.0,"
      "'bone':[[[1,2,3],[1,2,4]],[[1,2,4],[1.5,2,4.5]]],'road_id':1,'lane_id':-1,'section_id':0,"
      "'world2ped':[[1,0,0,-1],[0,1,0,-2],[0,0,1,-3],[0,0,0,1]]}; d['bounding_boxes'].insert(18,w)",
  };
  test::TempDir dir;
  const std::vector<fs::path> paths = write_mutations(dir, statements);
  ASSERT_EQ(paths.size(), statements.size());

  const AnnoFrame f0 = read_anno_frame(paths[0]);
  EXPECT_TRUE(std::isnan(f0.speed));
  EXPECT_TRUE(std::isnan(f0.theta));
  EXPECT_TRUE(std::isnan(f0.boxes[1].speed));
  EXPECT_TRUE(std::isnan(f0.weather.fog_density));
  EXPECT_EQ(f0.x, real_frame().x);

  AnnoFrame f1 = read_anno_frame(paths[1]);
  EXPECT_EQ(f1.sensors.size(), 13u);
  EXPECT_EQ(f1.find_sensor("GNSS"), nullptr);
  f1.index = 93;
  expect_frames_equal(f1, real_frame());

  const AnnoFrame f2 = read_anno_frame(paths[2]);
  EXPECT_TRUE(f2.boxes[2].is_static_vehicle());
  EXPECT_EQ(f2.boxes[2].color, "");
  EXPECT_EQ(f2.boxes[2].base_type, "");
  EXPECT_EQ(f2.boxes[2].light_state, "131");

  const AnnoFrame f3 = read_anno_frame(paths[3]);
  ASSERT_EQ(f3.boxes.size(), 23u);
  const BoundingBox& w = f3.boxes[18];
  EXPECT_EQ(w.cls, BoxClass::kWalker);
  EXPECT_EQ(w.gender, "female");
  EXPECT_EQ(w.age, "adult");
  EXPECT_EQ(w.num_points, 5);
  EXPECT_EQ(w.distance, 12.5);
  ASSERT_EQ(w.bone.size(), 2u);
  EXPECT_EQ(w.bone[1][1], Vec3(1.5, 2, 4.5));
  EXPECT_TRUE(w.has_world2local);
  EXPECT_EQ(w.world2local(2, 3), -3.0);
  EXPECT_EQ(w.world_cord.size(), 8u);
  EXPECT_EQ(w.semantic_tags, std::vector<int>{12});
  EXPECT_EQ(f3.boxes[19].cls, BoxClass::kTrafficLight);
  const auto summary = json_summary(f3);
  EXPECT_EQ(summary["boxes"]["by_class"]["walker"], 1);
}

TEST(AnnoReaderTest, BadWalkerAndSignShapes) {
  const std::vector<Mutation> cases = {
      {"w=dict(d['bounding_boxes'][1]); w['class']='walker'; d['bounding_boxes'].append(w)", "bounding_boxes[22].gender",
       "missing required field (class walker)"},
      {"w=dict(d['bounding_boxes'][1]); w['class']='walker'; w['gender']='male'; w['age']='adult';"
       " w['bone']=[[[1,2,3]]]; d['bounding_boxes'].append(w)",
       "bounding_boxes[22].bone", "segment 0"},
      {"s=d['bounding_boxes'][19]; del s['trigger_volume_location']", "bounding_boxes[19].trigger_volume_location",
       "missing"},
  };
  test::TempDir dir;
  std::vector<std::string> statements;
  for (const Mutation& m : cases) statements.push_back(m.python);
  const std::vector<fs::path> paths = write_mutations(dir, statements);
  ASSERT_EQ(paths.size(), cases.size());
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].python);
    expect_data_error(paths[i], cases[i].field, cases[i].message);
  }
}

}  // namespace
}  // namespace dmoe::dataset
