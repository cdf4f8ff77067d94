// Writes a town as Bench2Drive's `TownXX_HD_map.npz` (bench2drive-format.md §4):
// np.savez_compressed of one member `arr.npy`, an object array of shape
// (N_roads, 2) whose rows are (road_id, road_dict), pickled (protocol 3) as
// numpy does (numpy.core.multiarray._reconstruct + numpy.ndarray +
// numpy.dtype('O') + BUILD state with the elements as one flat list), inside a
// .npy v1.0 header, in a deflated zip container.
//
// road_dict: {lane_id: [segment, ...], ..., 'Trigger_Volumes': [...]} (the
// key only when the road has trigger volumes). Per driving lane three
// segments: the left marking, the right marking (points shifted by -/+ half
// the lane width along the right vector; ((x, y, z), (roll, pitch, yaw)) each),
// and the 'Center' line (((x, y, z), (roll, pitch, yaw), is_junction) each)
// with TopologyType, Left and Right. Parking lanes are not written (CARLA's
// generate_waypoints yields driving lanes only); they appear as neighbours.
#pragma once

#include <filesystem>
#include <string>

#include "dmoe/synth/town.h"

namespace dmoe::synth {

// The pickle stream of the object array (what follows the .npy header).
std::string pickle_hd_map(const Town& town);
// The complete .npy file (v1.0 header + pickle).
std::string npy_object_array(std::string_view pickle, std::size_t rows, std::size_t cols);
// A zip archive with one deflated member (fixed 1980-01-01 timestamp: deterministic).
std::string zip_single(std::string_view member_name, std::string_view data, int level = 6);
// Everything: TownXX_HD_map.npz bytes.
std::string encode_hd_map_npz(const Town& town, int level = 6);
// Writes DIR/<town>_HD_map.npz atomically; returns the path.
std::filesystem::path write_hd_map(const Town& town, const std::filesystem::path& dir, int level = 6);

}  // namespace dmoe::synth
