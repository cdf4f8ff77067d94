// Named torch tensors from and to safetensors files, and loading a module's
// parameters and buffers by name (pretrained PaliGemma / pi0 weights, the
// trainer's checkpoints). The format itself is safetensors.h (torch-free).
#pragma once

#include <torch/nn/module.h>
#include <torch/types.h>

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "dmoe/model/safetensors.h"

namespace dmoe::model {

using NamedTensors = std::vector<std::pair<std::string, torch::Tensor>>;

// The LibTorch type of a safetensors dtype; nullopt for those LibTorch 1.13
// lacks (U16, U32, U64, the F4 / F6 / F8 types).
std::optional<torch::ScalarType> torch_dtype(Dtype dtype);
// The safetensors dtype of a LibTorch type; nullopt for the quantized ones and
// complex double.
std::optional<Dtype> safetensors_dtype(torch::ScalarType type);

struct ReadOptions {
  // F16, BF16 and F64 tensors come back as float32 (exact for F16 / BF16);
  // integer and bool tensors keep their type either way.
  bool to_float32 = false;
};

// Every tensor of a file, a sharded checkpoint's index.json or a list of
// files, in file order, as CPU tensors of the file's dtype (see ReadOptions).
// A dtype LibTorch lacks is Error(kDataErr) naming the tensor; so is a BOOL
// byte other than 0 / 1.
NamedTensors read_tensors(const std::filesystem::path& file_or_index, const ReadOptions& options = {});
NamedTensors read_tensors(const std::vector<std::filesystem::path>& files, const ReadOptions& options = {});
// One tensor of an open file (`info` is one of file.tensors()).
torch::Tensor read_tensor(const SafetensorsFile& file, const TensorInfo& info,
                          const ReadOptions& options = {});

struct WriteOptions {
  // Floating tensors are written as this type (F32 by default); nullopt
  // keeps each tensor's own type (e.g. bfloat16 stays BF16).
  std::optional<torch::ScalarType> float_type = torch::kFloat;
  // Caller metadata after {"format": "pt"}.
  Metadata metadata;
};

// Writes contiguous CPU copies of `tensors` (any device, layout or strides)
// atomically in the reference writer's layout (safetensors.h). Names must be
// distinct.
void write_tensors(const std::filesystem::path& path, const NamedTensors& tensors,
                   const WriteOptions& options = {});

// A module's parameters then buffers with their full names (the state dict).
NamedTensors state_tensors(const torch::nn::Module& module);

// File name -> module name. nullopt drops the tensor on purpose (reported as
// `ignored`, never an error). An empty NameMap is the identity.
using NameMap = std::function<std::optional<std::string>(std::string_view)>;

struct LoadOptions {
  // strict: every module tensor must be loaded and every (mapped) file tensor
  // must have a module tensor. Partial (false): both are only reported.
  // A mis-shaped tensor, a dtype that cannot be converted, or two file
  // tensors mapped to one module tensor are errors in both modes.
  bool strict = true;
};

struct LoadReport {
  std::vector<std::string> loaded;      // module names that were set, in module order
  std::vector<std::string> missing;     // module names without a tensor in the file(s)
  std::vector<std::string> unexpected;  // file names whose mapped name the module lacks
  std::vector<std::string> ignored;     // file names the NameMap dropped
};

// Copies the file tensors into the module's named_parameters() and
// named_buffers() (no gradient recorded; converted to each target's dtype
// and device: F16 / BF16 / F32 / F64 convert among themselves, other dtypes
// must match). Only the tensors that are loaded are read. Errors
// (Error(kDataErr)) name the file and tensor, and for a shape mismatch both
// shapes.
LoadReport load_into(torch::nn::Module& module, const std::filesystem::path& file_or_index,
                     const NameMap& map = {}, const LoadOptions& options = {});
LoadReport load_into(torch::nn::Module& module, const std::vector<std::filesystem::path>& files,
                     const NameMap& map = {}, const LoadOptions& options = {});
LoadReport load_into(torch::nn::Module& module, const SafetensorsCheckpoint& checkpoint,
                     const NameMap& map = {}, const LoadOptions& options = {});

// A pretrained PaliGemma (Hugging Face, any transformers layout) or pi0
// (openpi / lerobot) checkpoint into a model with the spec's parameter names:
// a partial load over map_pretrained_name (pretrained.h), shapes checked.
// `unexpected` also lists the names the map does not know.
LoadReport load_pretrained(torch::nn::Module& module, const std::filesystem::path& file_or_index);

}  // namespace dmoe::model
