// The label vocabulary: the camera labels and the candidate views over the
// rig's cameras, training ids, and the skill schemes' class tables with the
// drivemoe7 aliases.
#include <gtest/gtest.h>

#include "dmoe/dataset/camera.h"
#include "dmoe/dataset/scenario_types.h"
#include "dmoe/labels/camera_label.h"
#include "dmoe/labels/skill_classes.h"

namespace dmoe::labels {
namespace {

TEST(CameraLabels, NamesAreTheRigSensorsAndNull) {
  EXPECT_STREQ(camera_label_name(CameraLabel::kNull), "NULL");
  EXPECT_STREQ(camera_label_name(CameraLabel::kBackLeft), "CAM_BACK_LEFT");
  for (CameraLabel l : kAllCameraLabels) {
    EXPECT_EQ(camera_label_from_name(camera_label_name(l)), l);
    const auto cam = label_camera(l);
    EXPECT_EQ(cam.has_value(), l != CameraLabel::kNull);
    if (cam) {
      EXPECT_STREQ(camera_label_name(l), dataset::camera_sensor(*cam));
      EXPECT_EQ(camera_label_of(*cam), l);
    }
  }
  // The front view is always an input, never a label.
  EXPECT_FALSE(camera_label_of(dataset::Camera::kFront));
  EXPECT_FALSE(camera_label_from_name("CAM_FRONT"));
  EXPECT_FALSE(camera_label_from_name("null"));
}

TEST(CameraLabels, TrainingIdsFollowGetCamId) {
  EXPECT_EQ(camera_training_id(CameraLabel::kFrontLeft), 0);
  EXPECT_EQ(camera_training_id(CameraLabel::kFrontRight), 1);
  EXPECT_EQ(camera_training_id(CameraLabel::kBack), 2);
  EXPECT_EQ(camera_training_id(CameraLabel::kNull), 2);
  EXPECT_EQ(camera_training_id(CameraLabel::kBackLeft), 3);
  EXPECT_EQ(camera_training_id(CameraLabel::kBackRight), 4);
  EXPECT_EQ(candidate_view_names(),
            (std::array<std::string_view, kCandidateViewCount>{
                "CAM_FRONT_LEFT", "CAM_FRONT_RIGHT", "CAM_BACK", "CAM_BACK_LEFT", "CAM_BACK_RIGHT"}));
}

TEST(RigCameras, SensorNamesAndFolders) {
  EXPECT_STREQ(dataset::camera_sensor(dataset::Camera::kFrontRight), "CAM_FRONT_RIGHT");
  EXPECT_STREQ(dataset::camera_folder(dataset::Camera::kBack), "rgb_back");
  for (dataset::Camera c : dataset::kAllCameras)
    EXPECT_EQ(dataset::camera_from_sensor(dataset::camera_sensor(c)), c);
  EXPECT_FALSE(dataset::camera_from_sensor("LIDAR_TOP"));
}

TEST(SkillClasses, DriveMoE7TableWithAliases) {
  EXPECT_EQ(skill_from_label("MERGING_JUNCTION"), Skill::kMerging);
  EXPECT_EQ(skill_from_label("MERGING_HIGHWAY"), Skill::kMerging);
  EXPECT_EQ(skill_from_label("PARKING_EXIT"), Skill::kParkingExit);
  EXPECT_EQ(skill_from_label("OVERTAKING"), Skill::kOvertaking);
  EXPECT_EQ(skill_from_label("EMERGENCY_BRAKE"), Skill::kEmergencyBrake);
  EXPECT_EQ(skill_from_label("GIVEWAY_HIGHWAY"), Skill::kGiveway);
  EXPECT_EQ(skill_from_label("TRAFFIC_LIGHT"),
            Skill::kTrafficSign);  // the code's mapping (§3.1 "Contradiction")
  EXPECT_EQ(skill_from_label("NORMAL"), Skill::kNormal);
  EXPECT_FALSE(skill_from_label("normal"));
  // Aliases are no class names.
  EXPECT_FALSE(scheme_class_id(SkillScheme::kDriveMoE7, "TRAFFIC_LIGHT"));
  for (const SkillAlias& a : kDriveMoE7Aliases)
    EXPECT_FALSE(scheme_class_id(SkillScheme::kDriveMoE7, a.label));
}

TEST(SkillClasses, SchemeTables) {
  ASSERT_EQ(scheme_classes(SkillScheme::kB2d5).size(), 5u);
  EXPECT_EQ(scheme_classes(SkillScheme::kB2d5)[2].name, "Emergency_Brake");
  ASSERT_EQ(scheme_classes(SkillScheme::kDriveMoE6).size(), 6u);
  EXPECT_EQ(scheme_classes(SkillScheme::kDriveMoE6)[5].name, "TRAFFIC_SIGN");
  ASSERT_EQ(scheme_classes(SkillScheme::kDriveMoE7).size(), 7u);
  ASSERT_EQ(scheme_classes(SkillScheme::kScenario13).size(), 13u);
  EXPECT_EQ(scheme_classes(SkillScheme::kScenario13)[11].name, "NON_SIGNALIZED_JUNCTION_TURN");
  ASSERT_EQ(scheme_classes(SkillScheme::kScenario44).size(), dataset::kScenarioTypeCount);
  EXPECT_EQ(scheme_classes(SkillScheme::kScenario44)[0].name, dataset::scenario_types()[0].name);
  for (SkillScheme s : kAllSchemes) {
    EXPECT_EQ(scheme_from_name(scheme_name(s)), s);
    const auto classes = scheme_classes(s);
    for (std::size_t i = 0; i < classes.size(); ++i) {
      EXPECT_EQ(classes[i].id, static_cast<int>(i));
      EXPECT_EQ(scheme_class_id(s, classes[i].name), static_cast<int>(i));
    }
  }
  for (Skill k : kAllSkills)
    EXPECT_EQ(scheme_class_id(SkillScheme::kDriveMoE7, skill_name(k)), static_cast<int>(k));
  EXPECT_TRUE(scheme_multi_label(SkillScheme::kB2d5));
  EXPECT_TRUE(scheme_per_frame(SkillScheme::kDriveMoE7));
  EXPECT_FALSE(scheme_from_name("drivemoe8"));
}

}  // namespace
}  // namespace dmoe::labels
