// Named torch tensors <-> safetensors files, and loading modules by name.
#include "dmoe/model/weights.h"

#include <torch/nn/module.h>

#include <unordered_map>

#include "dmoe/core/error.h"
#include "dmoe/model/pretrained.h"

namespace dmoe::model {

namespace {

std::string shape_string(c10::IntArrayRef shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

bool is_float_dtype(Dtype d) {
  return d == Dtype::kF16 || d == Dtype::kBF16 || d == Dtype::kF32 || d == Dtype::kF64;
}

// The file's tensor in its own type (no conversion), on the CPU.
torch::Tensor read_raw(const SafetensorsFile& file, const TensorInfo& info) {
  const auto type = torch_dtype(info.dtype);
  if (!type)
    throw_data_error(file.path(), info.name + ".dtype",
                     std::string(dtype_name(info.dtype)) + " has no LibTorch 1.13 type");
  torch::Tensor t = torch::empty(info.shape, torch::TensorOptions().dtype(*type));
  file.read(info, t.data_ptr());
  if (*type == torch::kBool) {
    const auto* b = static_cast<const std::uint8_t*>(t.data_ptr());
    for (std::int64_t i = 0; i < info.numel(); ++i)
      if (b[i] > 1)
        throw_data_error(file.path(), info.name, "BOOL byte " + std::to_string(b[i]) + " is not 0 or 1");
  }
  return t;
}

}  // namespace

std::optional<torch::ScalarType> torch_dtype(Dtype dtype) {
  switch (dtype) {
    case Dtype::kBool:
      return torch::kBool;
    case Dtype::kU8:
      return torch::kByte;
    case Dtype::kI8:
      return torch::kChar;
    case Dtype::kI16:
      return torch::kShort;
    case Dtype::kI32:
      return torch::kInt;
    case Dtype::kI64:
      return torch::kLong;
    case Dtype::kF16:
      return torch::kHalf;
    case Dtype::kBF16:
      return torch::kBFloat16;
    case Dtype::kF32:
      return torch::kFloat;
    case Dtype::kF64:
      return torch::kDouble;
    case Dtype::kC64:
      return torch::kComplexFloat;
    default:
      return std::nullopt;
  }
}

std::optional<Dtype> safetensors_dtype(torch::ScalarType type) {
  for (int i = 0; i <= static_cast<int>(Dtype::kU64); ++i) {
    const auto d = static_cast<Dtype>(i);
    if (torch_dtype(d) == type) return d;
  }
  return std::nullopt;
}

torch::Tensor read_tensor(const SafetensorsFile& file, const TensorInfo& info, const ReadOptions& options) {
  torch::Tensor t = read_raw(file, info);
  if (options.to_float32 && is_float_dtype(info.dtype) && info.dtype != Dtype::kF32) t = t.to(torch::kFloat);
  return t;
}

namespace {

NamedTensors read_all(const SafetensorsCheckpoint& c, const ReadOptions& options) {
  NamedTensors out;
  out.reserve(c.tensors().size());
  for (const auto& e : c.tensors()) out.emplace_back(e.info->name, read_tensor(*e.file, *e.info, options));
  return out;
}

}  // namespace

NamedTensors read_tensors(const std::filesystem::path& file_or_index, const ReadOptions& options) {
  return read_all(SafetensorsCheckpoint::open(file_or_index), options);
}

NamedTensors read_tensors(const std::vector<std::filesystem::path>& files, const ReadOptions& options) {
  return read_all(SafetensorsCheckpoint::open(files), options);
}

void write_tensors(const std::filesystem::path& path, const NamedTensors& tensors,
                   const WriteOptions& options) {
  const std::string source = path.string();
  std::vector<torch::Tensor> keep;  // the CPU copies the views point into
  std::vector<TensorBytes> views;
  keep.reserve(tensors.size());
  views.reserve(tensors.size());
  for (const auto& [name, tensor] : tensors) {
    if (!tensor.defined()) throw_data_error(source, name, "undefined tensor");
    torch::Tensor t = tensor.detach();
    if (t.is_sparse() || t.is_quantized())
      throw_data_error(source, name, "sparse and quantized tensors are not written");
    if (options.float_type && t.is_floating_point()) t = t.to(*options.float_type);
    t = t.to(torch::kCPU).contiguous();
    const auto dtype = safetensors_dtype(t.scalar_type());
    if (!dtype)
      throw_data_error(source, name, std::string("type ") + c10::toString(t.scalar_type()) + " has no dtype");
    TensorBytes v;
    v.name = name;
    v.dtype = *dtype;
    v.shape.assign(t.sizes().begin(), t.sizes().end());
    v.bytes = std::string_view(static_cast<const char*>(t.data_ptr()), t.numel() * t.element_size());
    views.push_back(std::move(v));
    keep.push_back(std::move(t));
  }
  write_safetensors(path, views, options.metadata);
}

NamedTensors state_tensors(const torch::nn::Module& module) {
  NamedTensors out;
  for (const auto& p : module.named_parameters()) out.emplace_back(p.key(), p.value());
  for (const auto& b : module.named_buffers()) out.emplace_back(b.key(), b.value());
  return out;
}

// ---- load_into ------------------------------------------------------------

LoadReport load_into(torch::nn::Module& module, const SafetensorsCheckpoint& checkpoint, const NameMap& map,
                     const LoadOptions& options) {
  const NamedTensors targets = state_tensors(module);
  std::unordered_map<std::string_view, std::size_t> target_index;
  for (std::size_t i = 0; i < targets.size(); ++i) target_index.emplace(targets[i].first, i);

  LoadReport report;
  // Target index -> checkpoint entry.
  std::vector<const SafetensorsCheckpoint::Entry*> source(targets.size(), nullptr);
  for (const auto& e : checkpoint.tensors()) {
    const std::string& name = e.info->name;
    std::optional<std::string> to = map ? map(name) : std::optional<std::string>(name);
    if (!to) {
      report.ignored.push_back(name);
      continue;
    }
    const auto it = target_index.find(*to);
    if (it == target_index.end()) {
      report.unexpected.push_back(name);
      continue;
    }
    if (source[it->second])
      throw_data_error(e.file->path(), name,
                       "maps to '" + *to + "', as does '" + source[it->second]->info->name + "'");
    source[it->second] = &e;
  }
  for (std::size_t i = 0; i < targets.size(); ++i)
    if (!source[i]) report.missing.push_back(targets[i].first);
  if (options.strict && (!report.missing.empty() || !report.unexpected.empty())) {
    std::string what;
    if (!report.missing.empty())
      what += std::to_string(report.missing.size()) + " module tensor(s) missing from the file, first '" +
              report.missing.front() + "'";
    if (!report.unexpected.empty())
      what += std::string(what.empty() ? "" : "; ") + std::to_string(report.unexpected.size()) +
              " file tensor(s) the module lacks, first '" + report.unexpected.front() + "'";
    throw_data_error(checkpoint.description(),
                     !report.missing.empty() ? report.missing.front() : report.unexpected.front(),
                     what + " (strict load)");
  }

  // Check every shape and dtype before changing anything.
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!source[i]) continue;
    const TensorInfo& info = *source[i]->info;
    const torch::Tensor& dst = targets[i].second;
    const std::string& file = source[i]->file->path();
    const std::string label =
        info.name == targets[i].first ? info.name : info.name + " -> " + targets[i].first;
    if (c10::IntArrayRef(info.shape) != dst.sizes())
      throw_data_error(file, info.name,
                       "shape " + shape_string(info.shape) + " in the file, " + shape_string(dst.sizes()) +
                           " in the module (" + label + ")");
    const auto type = torch_dtype(info.dtype);
    const bool ok =
        type && (*type == dst.scalar_type() || (is_float_dtype(info.dtype) && dst.is_floating_point()));
    if (!ok)
      throw_data_error(file, info.name,
                       "dtype " + std::string(dtype_name(info.dtype)) +
                           " in the file cannot be loaded into " + c10::toString(dst.scalar_type()) + " (" +
                           label + ")");
  }

  torch::NoGradGuard no_grad;
  for (std::size_t i = 0; i < targets.size(); ++i) {
    if (!source[i]) continue;
    const TensorInfo& info = *source[i]->info;
    torch::Tensor dst = targets[i].second;
    const auto type = *torch_dtype(info.dtype);
    if (type == dst.scalar_type() && dst.device().is_cpu() && dst.is_contiguous() && type != torch::kBool) {
      source[i]->file->read(info, dst.data_ptr());  // straight into the parameter
    } else {
      dst.copy_(read_raw(*source[i]->file, info));
    }
    report.loaded.push_back(targets[i].first);
  }
  return report;
}

LoadReport load_into(torch::nn::Module& module, const std::filesystem::path& file_or_index,
                     const NameMap& map, const LoadOptions& options) {
  return load_into(module, SafetensorsCheckpoint::open(file_or_index), map, options);
}

LoadReport load_into(torch::nn::Module& module, const std::vector<std::filesystem::path>& files,
                     const NameMap& map, const LoadOptions& options) {
  return load_into(module, SafetensorsCheckpoint::open(files), map, options);
}

LoadReport load_pretrained(torch::nn::Module& module, const std::filesystem::path& file_or_index) {
  LoadReport r = load_into(
      module, file_or_index, [](std::string_view n) { return map_pretrained_name(n); },
      LoadOptions{.strict = false});
  // Names the map does not know are unexpected, not deliberately ignored.
  std::vector<std::string> ignored;
  for (std::string& n : r.ignored) {
    if (classify_pretrained_name(n).kind == PretrainedName::Kind::kUnknown)
      r.unexpected.push_back(std::move(n));
    else
      ignored.push_back(std::move(n));
  }
  r.ignored = std::move(ignored);
  return r;
}

}  // namespace dmoe::model
