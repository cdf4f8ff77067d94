// The human-readable side of `dmoe eval-open-loop`: the markdown table of the
// headline figures and the self-contained report.html (inline CSS, pictures
// as base64 PNG data URIs: opens offline). Pictures per frame: the BEV (ego
// frame, x forward = up, 8 px/m; actor boxes at t and their future centres,
// true trajectory green, predicted red, the ego box at each predicted step,
// red where it overlaps an actor) and the front camera with both trajectories
// projected on the ground (the Bench2Drive rig's CAM_FRONT mount and FOV,
// dataset/camera_rig.h, scaled to the stored image size), beside the five
// candidate views with the router's choice outlined green and the label's
// view yellow. Torch-free.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "dmoe/core/ordered_json.h"

namespace dmoe::eval_model {

struct FramePicture {
  std::string key, why;  // why: "seeded sample" / "worst FDE #1"
  int horizon = 0;
  std::vector<float> pred, truth;  // [H][2] metres, ego frame
  std::vector<float> boxes;        // [count][H][6] (boxes.npy)
  std::size_t box_count = 0;
  double ego_half_length = 2.4, ego_half_width = 1.0;
  std::vector<bool> collisions;                // per step, of pred
  std::string front_jpeg;                      // rgb_front.jpg bytes
  std::array<std::string, 5> candidate_jpegs;  // FL, FR, B, BL, BR
  int view = -1, gt_view = -1;
  Json facts;  // shown beside the pictures (ade, fde, classes, scenario)
};

// PNG bytes.
std::string draw_bev(const FramePicture& f);
std::string draw_cameras(const FramePicture& f);

std::string open_loop_table(const Json& report);
std::string open_loop_html(const Json& report, const std::vector<FramePicture>& frames);

}  // namespace dmoe::eval_model
