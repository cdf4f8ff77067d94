// Serialises an AnnoFrame as Bench2Drive writes it (data_collect.py::save,
// bench2drive-format.md §2): the top-level keys, every bounding-box class and
// every sensor with its keys in the on-disk order and with the on-disk types
// (ids as strings, the ego's semantic_tags nested [[14]], traffic-light state
// an int, light_state a string, image sizes ints, ...). Compact JSON (no
// indentation); floats as Python's json writes them (repr(): core/py_float.h;
// NaN, Infinity).
#pragma once

#include <string>

#include "dmoe/dataset/anno_frame.h"

namespace dmoe::dataset {

// Throws Error(kSoftware) when boxes[0] is not the ego.
std::string write_anno_json(const AnnoFrame& frame);

// The string CARLA's str(VehicleLightState) gives: a flag name for 0 or a
// single known bit ("NONE", "Position", "Special1", ...), else the decimal mask.
std::string light_state_string(std::uint32_t mask);

}  // namespace dmoe::dataset
