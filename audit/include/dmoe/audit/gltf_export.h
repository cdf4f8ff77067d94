// glTF 2.0 export of one frame's 3D scene (assimp's "gltf2" exporter), for
// inspection in any 3D viewer: every bounding box as a cuboid mesh (the ego
// in red, vehicles blue, emergency vehicles orange, walkers green, lights and
// signs yellow, props grey), the HD map's centre lines within `range_m` as
// thin ribbons 2 cm above the ground, and the ego's future positions as small
// markers.
// Axes: glTF is right-handed with +Y up; CARLA is left-handed with +Z up, so a
// CARLA point (x, y, z) relative to the ego becomes glTF (x, z, y) (swapping
// two axes turns left-handed into right-handed). Metres.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "dmoe/dataset/anno_frame.h"
#include "dmoe/dataset/hd_map.h"

namespace dmoe::audit {

class BevMap;

struct GltfStats {
  std::size_t meshes = 0;
  std::size_t nodes = 0;  // the root and one child per mesh
  std::size_t boxes = 0;  // cuboids, the ego included
  std::size_t lanes = 0;  // ribbons
  std::size_t future_markers = 0;
  std::vector<std::string> files;  // written, file names only (.gltf first, then .bin)
};

// Writes `out_gltf` (and its .bin buffer beside it, same stem). Files are
// exported into a temporary folder and renamed into place (never half-written).
// Throws Error(kCantCreate / kIoErr) on failure.
GltfStats export_gltf_scene(const dataset::AnnoFrame& frame, const std::vector<dataset::Vec3>& future,
                            const BevMap* map, double range_m, const std::filesystem::path& out_gltf);

}  // namespace dmoe::audit
