// Pictures of one frame for the audit report, with OpenCV:
//  - a BEV drawing in the ego frame (x forward = up, y right = right): the HD
//    map's centre lines as road strips, every bounding box, the ego's future
//    positions from the next anno frames, and the field-of-view wedge of each
//    marked camera (from the frame's sensor poses, else the Bench2Drive rig);
//  - a six-camera contact sheet from the clip's JPEGs (camera/rgb_*/NNNNN.jpg),
//    FL F FR over BL B BR as nuScenes draws it, each marked view outlined.
// A mark is one label source ("labels", "against", "truth") naming a camera;
// NULL / CAM_FRONT marks draw no wedge and no outline (they are captioned).
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/clip.h"
#include "dmoe/dataset/geometry.h"
#include "dmoe/dataset/hd_map.h"

namespace dmoe::audit {

struct ViewMark {
  std::string source;  // "labels", "against", "truth"
  std::string camera;  // a camera label / sensor name: "CAM_BACK_LEFT", "NULL", "CAM_FRONT"
};
// BGR colour of a mark's source: labels orange, against cyan, truth magenta, others green.
cv::Scalar mark_colour(const std::string& source);

// Centre lines of an HD map, subsampled to about 1 m, with bounding boxes for culling.
class BevMap {
 public:
  explicit BevMap(const dataset::HdMap& map);
  struct Line {
    std::vector<dataset::Vec2> points;  // world xy
    double min_x, min_y, max_x, max_y;
    bool junction = false;
  };
  const std::vector<Line>& lines() const { return lines_; }

 private:
  std::vector<Line> lines_;
};

struct BevOptions {
  double range_m = 40.0;  // half-width of the window
  int pixels = 480;       // image side
};

// `future`: world positions of the ego in the following frames. `map` may be null.
cv::Mat draw_bev(const dataset::AnnoFrame& frame, const std::vector<dataset::Vec3>& future, const BevMap* map,
                 const std::vector<ViewMark>& marks, const BevOptions& options, const std::string& caption);

// Reads camera/rgb_*/NNNNN.jpg of anno frame `frame_number`; a missing or
// unreadable image becomes a grey tile saying so.
cv::Mat contact_sheet(const dataset::Clip& clip, long long frame_number, const std::vector<ViewMark>& marks,
                      int tile_width, const std::string& caption);

}  // namespace dmoe::audit
