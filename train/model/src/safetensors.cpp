// The safetensors format (training-reference.md §1): the checks of the
// reference reader (`read_metadata`, `Metadata::validate`), the schema's
// (only dtype/shape/data_offsets, integers <= 2^48 - 1, string metadata) and
// duplicate keys (counted here: the reference parser keeps one silently).
#include "dmoe/model/safetensors.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <cstring>
#include <unordered_set>

#include "dmoe/core/error.h"
#include "dmoe/core/file_io.h"
#include "dmoe/core/json.h"
#include "dmoe/core/ordered_json.h"
#include "dmoe/core/utf8.h"

namespace dmoe::model {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian");

namespace {

struct DtypeRow {
  Dtype dtype;
  std::string_view name;
  int bits;
};
// In enum order.
constexpr std::array<DtypeRow, 22> kDtypes{{
    {Dtype::kBool, "BOOL", 8},
    {Dtype::kF4, "F4", 4},
    {Dtype::kF6E2M3, "F6_E2M3", 6},
    {Dtype::kF6E3M2, "F6_E3M2", 6},
    {Dtype::kU8, "U8", 8},
    {Dtype::kI8, "I8", 8},
    {Dtype::kF8E5M2, "F8_E5M2", 8},
    {Dtype::kF8E4M3, "F8_E4M3", 8},
    {Dtype::kF8E8M0, "F8_E8M0", 8},
    {Dtype::kF8E4M3Fnuz, "F8_E4M3FNUZ", 8},
    {Dtype::kF8E5M2Fnuz, "F8_E5M2FNUZ", 8},
    {Dtype::kI16, "I16", 16},
    {Dtype::kU16, "U16", 16},
    {Dtype::kF16, "F16", 16},
    {Dtype::kBF16, "BF16", 16},
    {Dtype::kI32, "I32", 32},
    {Dtype::kU32, "U32", 32},
    {Dtype::kF32, "F32", 32},
    {Dtype::kC64, "C64", 64},
    {Dtype::kF64, "F64", 64},
    {Dtype::kI64, "I64", 64},
    {Dtype::kU64, "U64", 64},
}};

const DtypeRow& row(Dtype d) { return kDtypes[static_cast<std::size_t>(d)]; }

std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

// numel x bits / 8, or nullopt on overflow or a sub-byte remainder.
std::optional<std::uint64_t> byte_size(Dtype dtype, const std::vector<std::int64_t>& shape,
                                       std::string* why) {
  std::uint64_t n = 1;
  for (std::int64_t d : shape) {
    if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(d), &n)) {
      *why = "numel of shape " + shape_string(shape) + " overflows";
      return std::nullopt;
    }
  }
  std::uint64_t bits = 0;
  if (__builtin_mul_overflow(n, static_cast<std::uint64_t>(dtype_bits(dtype)), &bits)) {
    *why = "byte size of " + std::string(dtype_name(dtype)) + " " + shape_string(shape) + " overflows";
    return std::nullopt;
  }
  if (bits % 8 != 0) {
    *why = std::to_string(n) + " elements of " + std::string(dtype_name(dtype)) +
           " are not a whole number of bytes";
    return std::nullopt;
  }
  return bits / 8;
}

// A non-negative integer <= 2^48 - 1 written without fraction or exponent.
std::uint64_t header_integer(json::Value v, const std::string& source, const std::string& field) {
  if (!v.is_integer() || v.as_int64() < 0 || static_cast<std::uint64_t>(v.as_int64()) > kMaxHeaderInteger)
    throw_data_error(source, field, "expected integers in 0..2^48-1");
  return static_cast<std::uint64_t>(v.as_int64());
}

// Refuses a key seen twice in `obj` (most JSON libraries keep one silently).
void refuse_duplicate_keys(json::Value obj, const std::string& source, const std::string& prefix) {
  std::unordered_set<std::string_view> seen;
  seen.reserve(obj.size());
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const std::string_view key = obj.key_at(i);
    if (!seen.insert(key).second)
      throw_data_error(source, prefix + std::string(key), "duplicate key in the header");
  }
}

TensorInfo parse_tensor(std::string_view name, json::Value v, const std::string& source) {
  const std::string n(name);
  if (!v.is_object()) throw_data_error(source, n, "expected an object with dtype, shape and data_offsets");
  refuse_duplicate_keys(v, source, n + ".");
  TensorInfo t;
  t.name = n;
  bool have_dtype = false, have_shape = false, have_offsets = false;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string_view key = v.key_at(i);
    const json::Value val = v.value_at(i);
    const std::string field = n + "." + std::string(key);
    if (key == "dtype") {
      if (!val.is_string()) throw_data_error(source, field, "expected a dtype name");
      const auto d = parse_dtype(val.as_string());
      if (!d) throw_data_error(source, field, "unknown dtype '" + std::string(val.as_string()) + "'");
      t.dtype = *d;
      have_dtype = true;
    } else if (key == "shape") {
      if (!val.is_array()) throw_data_error(source, field, "expected an array of integers");
      for (std::size_t j = 0; j < val.size(); ++j)
        t.shape.push_back(static_cast<std::int64_t>(header_integer(val.at(j), source, field)));
      have_shape = true;
    } else if (key == "data_offsets") {
      if (!val.is_array() || val.size() != 2) throw_data_error(source, field, "expected [BEGIN, END]");
      t.begin = header_integer(val.at(0), source, field);
      t.end = header_integer(val.at(1), source, field);
      have_offsets = true;
    } else {
      throw_data_error(source, field, "unknown key in a tensor entry (only dtype, shape, data_offsets)");
    }
  }
  if (!have_dtype) throw_data_error(source, n + ".dtype", "missing");
  if (!have_shape) throw_data_error(source, n + ".shape", "missing");
  if (!have_offsets) throw_data_error(source, n + ".data_offsets", "missing");
  return t;
}

Metadata parse_metadata(json::Value v, const std::string& source) {
  if (!v.is_object()) throw_data_error(source, "__metadata__", "expected an object of strings");
  refuse_duplicate_keys(v, source, "__metadata__.");
  Metadata out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!v.value_at(i).is_string())
      throw_data_error(source, "__metadata__." + std::string(v.key_at(i)),
                       std::string("expected a string, got ") + json::type_name(v.value_at(i).type()));
    out.emplace_back(v.key_at(i), v.value_at(i).as_string());
  }
  return out;
}

std::string errno_text(const char* what) { return std::string(what) + ": " + std::strerror(errno); }

// pread of exactly `n` bytes at `offset`; false when the file ends first.
bool pread_all(int fd, void* dst, std::size_t n, std::uint64_t offset, const std::string& source) {
  auto* p = static_cast<char*>(dst);
  while (n > 0) {
    const ssize_t got = ::pread(fd, p, n, static_cast<off_t>(offset));
    if (got < 0) {
      if (errno == EINTR) continue;
      throw Error(ExitCode::kIoErr, source, "", errno_text("read failed"));
    }
    if (got == 0) return false;
    p += got;
    n -= static_cast<std::size_t>(got);
    offset += static_cast<std::uint64_t>(got);
  }
  return true;
}

// Opens a regular file for reading. O_NONBLOCK: opening a FIFO without a
// writer would otherwise block in open(); it is refused after fstat instead.
int open_regular(const std::string& path, std::uint64_t* size) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw_no_input(path, errno_text("cannot open"));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const std::string why = errno_text("cannot stat");
    ::close(fd);
    throw_no_input(path, why);
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw_data_error(path, "", "not a regular file (a FIFO, device or folder cannot be read as safetensors)");
  }
  *size = static_cast<std::uint64_t>(st.st_size);
  return fd;
}

}  // namespace

std::string_view dtype_name(Dtype dtype) { return row(dtype).name; }

std::optional<Dtype> parse_dtype(std::string_view name) {
  for (const DtypeRow& r : kDtypes)
    if (r.name == name) return r.dtype;
  return std::nullopt;
}

int dtype_bits(Dtype dtype) { return row(dtype).bits; }

std::int64_t TensorInfo::numel() const {
  std::int64_t n = 1;
  for (std::int64_t d : shape) n *= d;
  return n;
}

const TensorInfo* Header::find(std::string_view name) const {
  for (const TensorInfo& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

Header parse_header(std::string_view text, std::uint64_t file_size, const std::string& source) {
  Header h;
  h.header_bytes = text.size();
  if (!utf8_valid(text)) throw_data_error(source, "header", "not valid UTF-8");
  if (text.empty() || text.front() != '{') throw_data_error(source, "header", "does not start with '{'");
  // Right padding with spaces is allowed; the JSON parser would accept other
  // whitespace too, so strip the spaces and let the parser see the rest.
  std::size_t len = text.size();
  while (len > 0 && text[len - 1] == ' ') --len;
  const json::Document doc =
      json::Document::parse(std::string(text.substr(0, len)), source, json::ParseOptions{.max_depth = 8});
  const json::Value root = doc.root();
  if (!root.is_object()) throw_data_error(source, "header", "expected a JSON object");
  refuse_duplicate_keys(root, source, "");
  for (std::size_t i = 0; i < root.size(); ++i) {
    const std::string_view key = root.key_at(i);
    if (key == "__metadata__")
      h.metadata = parse_metadata(root.value_at(i), source);
    else
      h.tensors.push_back(parse_tensor(key, root.value_at(i), source));
  }
  std::sort(h.tensors.begin(), h.tensors.end(), [](const TensorInfo& a, const TensorInfo& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  std::uint64_t at = 0;
  const TensorInfo* prev = nullptr;
  for (const TensorInfo& t : h.tensors) {
    const std::string field = t.name + ".data_offsets";
    const std::string offsets = "[" + std::to_string(t.begin) + ", " + std::to_string(t.end) + "]";
    if (t.end < t.begin) throw_data_error(source, field, offsets + ": END before BEGIN");
    if (t.begin > at)
      throw_data_error(source, field,
                       offsets + " leaves a hole: bytes " + std::to_string(at) + ".." +
                           std::to_string(t.begin) + " of the data buffer belong to no tensor");
    if (t.begin < at)
      throw_data_error(source, field,
                       offsets + " overlaps " +
                           (prev ? "tensor '" + prev->name + "'" : std::string("another tensor")) +
                           " (which ends at " + std::to_string(at) + ")");
    std::string why;
    const auto need = byte_size(t.dtype, t.shape, &why);
    if (!need) throw_data_error(source, t.name + ".shape", why);
    if (t.bytes() != *need)
      throw_data_error(source, field,
                       offsets + " holds " + std::to_string(t.bytes()) + " bytes, but " +
                           std::string(dtype_name(t.dtype)) + " " + shape_string(t.shape) + " needs " +
                           std::to_string(*need));
    at = t.end;
    prev = &t;
  }
  const std::uint64_t expect = 8 + h.header_bytes + at;
  if (expect != file_size)
    throw_data_error(source, "data_offsets",
                     "the tensors end at byte " + std::to_string(expect) + " but the file has " +
                         std::to_string(file_size) +
                         (file_size > expect ? " (trailing bytes)" : " (truncated)"));
  return h;
}

// ---- SafetensorsFile ------------------------------------------------------

SafetensorsFile::SafetensorsFile(std::string path, int fd, Header header)
    : path_(std::move(path)), fd_(fd), header_(std::move(header)) {}

SafetensorsFile::SafetensorsFile(SafetensorsFile&& o) noexcept
    : path_(std::move(o.path_)), fd_(std::exchange(o.fd_, -1)), header_(std::move(o.header_)) {}

SafetensorsFile& SafetensorsFile::operator=(SafetensorsFile&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = std::exchange(o.fd_, -1);
    header_ = std::move(o.header_);
  }
  return *this;
}

SafetensorsFile::~SafetensorsFile() {
  if (fd_ >= 0) ::close(fd_);
}

SafetensorsFile SafetensorsFile::open(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::uint64_t size = 0;
  const int fd = open_regular(name, &size);
  // Close on every refusal below.
  struct Guard {
    int fd;
    ~Guard() {
      if (fd >= 0) ::close(fd);
    }
  } guard{fd};
  if (size < 8)
    throw_data_error(name, "header length",
                     "file is " + std::to_string(size) + " bytes, shorter than the 8-byte header length");
  unsigned char len[8];
  if (!pread_all(fd, len, 8, 0, name)) throw_data_error(name, "header length", "file shrank while reading");
  std::uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | len[i];
  if (n > kMaxHeaderBytes)
    throw_data_error(name, "header length",
                     std::to_string(n) + " bytes, above the limit of " + std::to_string(kMaxHeaderBytes));
  if (8 + n > size)
    throw_data_error(
        name, "header length",
        std::to_string(n) + " bytes run past the end of the file (" + std::to_string(size) + " bytes)");
  std::string text(static_cast<std::size_t>(n), '\0');
  if (!pread_all(fd, text.data(), text.size(), 8, name))
    throw_data_error(name, "header", "file shrank while reading");
  Header header = parse_header(text, size, name);
  guard.fd = -1;
  return SafetensorsFile(name, fd, std::move(header));
}

void SafetensorsFile::read(const TensorInfo& info, void* dst) const {
  if (info.bytes() == 0) return;
  if (!pread_all(fd_, dst, static_cast<std::size_t>(info.bytes()), header_.data_start() + info.begin, path_))
    throw_data_error(path_, info.name, "file ends inside the tensor's bytes (it shrank after it was opened)");
}

std::string SafetensorsFile::read(const TensorInfo& info) const {
  std::string out(static_cast<std::size_t>(info.bytes()), '\0');
  read(info, out.data());
  return out;
}

// ---- writer ---------------------------------------------------------------

std::string serialize_safetensors(const std::vector<TensorBytes>& tensors, const Metadata& metadata,
                                  const std::string& source) {
  std::vector<const TensorBytes*> order;
  order.reserve(tensors.size());
  for (const TensorBytes& t : tensors) {
    if (t.name.empty() || t.name == "__metadata__" || !utf8_valid(t.name))
      throw_data_error(source, t.name, "not a valid tensor name (empty, __metadata__ or not UTF-8)");
    for (std::int64_t d : t.shape)
      if (d < 0 || static_cast<std::uint64_t>(d) > kMaxHeaderInteger)
        throw_data_error(source, t.name + ".shape", "dimension " + std::to_string(d) + " out of range");
    std::string why;
    const auto need = byte_size(t.dtype, t.shape, &why);
    if (!need) throw_data_error(source, t.name + ".shape", why);
    if (t.bytes.size() != *need)
      throw_data_error(source, t.name,
                       std::to_string(t.bytes.size()) + " bytes given, " + std::string(dtype_name(t.dtype)) +
                           " " + shape_string(t.shape) + " needs " + std::to_string(*need));
    order.push_back(&t);
  }
  std::sort(order.begin(), order.end(), [](const TensorBytes* a, const TensorBytes* b) {
    return a->dtype != b->dtype ? a->dtype > b->dtype : a->name < b->name;
  });
  std::unordered_set<std::string_view> seen;
  for (const TensorBytes* t : order)
    if (!seen.insert(t->name).second) throw_data_error(source, t->name, "duplicate tensor name");

  Json meta = Json::object();
  meta["format"] = "pt";
  for (const auto& [k, v] : metadata) {
    if (!utf8_valid(k) || !utf8_valid(v)) throw_data_error(source, "__metadata__." + k, "not UTF-8");
    meta[k] = v;
  }
  Json head = Json::object();
  head["__metadata__"] = std::move(meta);
  std::uint64_t offset = 0;
  for (const TensorBytes* t : order) {
    Json e = Json::object();
    e["dtype"] = std::string(dtype_name(t->dtype));
    e["shape"] = t->shape;
    e["data_offsets"] = Json::array({offset, offset + t->bytes.size()});
    offset += t->bytes.size();
    head[t->name] = std::move(e);
  }
  std::string text = head.dump();
  text.append((8 - text.size() % 8) % 8, ' ');
  if (text.size() > kMaxHeaderBytes)
    throw_data_error(source, "header", "above " + std::to_string(kMaxHeaderBytes) + " bytes");

  std::string out;
  out.reserve(8 + text.size() + offset);
  std::uint64_t n = text.size();
  for (int i = 0; i < 8; ++i, n >>= 8) out.push_back(static_cast<char>(n & 0xFF));
  out += text;
  for (const TensorBytes* t : order) out.append(t->bytes);
  return out;
}

void write_safetensors(const std::filesystem::path& path, const std::vector<TensorBytes>& tensors,
                       const Metadata& metadata) {
  write_file_atomic(path, serialize_safetensors(tensors, metadata, path.string()));
}

// ---- sharded checkpoints --------------------------------------------------

bool is_safetensors_index(const std::filesystem::path& path) {
  const std::string name = path.filename().string();
  constexpr std::string_view kSuffix = ".index.json";
  return name.size() > kSuffix.size() && name.ends_with(kSuffix);
}

SafetensorsIndex read_safetensors_index(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::uint64_t size = 0;
  const int fd = open_regular(name, &size);
  constexpr std::uint64_t kMaxIndex = std::uint64_t{1} << 28;
  if (size > kMaxIndex) {
    ::close(fd);
    throw_data_error(name, "", "index file above " + std::to_string(kMaxIndex) + " bytes");
  }
  std::string text(static_cast<std::size_t>(size), '\0');
  bool ok = false;
  try {
    ok = pread_all(fd, text.data(), text.size(), 0, name);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  if (!ok) throw_data_error(name, "", "file shrank while reading");

  const json::Document doc = json::Document::parse(std::move(text), name);
  const json::Value root = doc.root();
  if (!root.is_object()) throw_data_error(name, "", "expected a JSON object");
  refuse_duplicate_keys(root, name, "");
  const json::Value map = root.find("weight_map");
  if (!map.is_object())
    throw_data_error(name, "weight_map", "expected an object of tensor name -> shard file");
  refuse_duplicate_keys(map, name, "weight_map.");
  SafetensorsIndex out;
  std::vector<std::string> shard_names;
  const std::filesystem::path dir = path.parent_path();
  for (std::size_t i = 0; i < map.size(); ++i) {
    const std::string field = "weight_map." + std::string(map.key_at(i));
    const json::Value v = map.value_at(i);
    if (!v.is_string()) throw_data_error(name, field, "expected a shard file name");
    const std::filesystem::path shard(std::string(v.as_string()));
    bool up = false;
    for (const auto& part : shard) up = up || part == "..";
    if (shard.empty() || shard.is_absolute() || up)
      throw_data_error(name, field,
                       "shard '" + shard.string() + "' is not a relative name inside the index's folder");
    const auto it = std::find(shard_names.begin(), shard_names.end(), shard.string());
    std::size_t k = static_cast<std::size_t>(it - shard_names.begin());
    if (it == shard_names.end()) {
      shard_names.push_back(shard.string());
      out.shards.push_back(dir / shard);
    }
    out.weight_map.emplace_back(map.key_at(i), k);
  }
  return out;
}

SafetensorsCheckpoint SafetensorsCheckpoint::open(const std::filesystem::path& file_or_index) {
  SafetensorsCheckpoint c;
  if (!is_safetensors_index(file_or_index)) {
    c.add(SafetensorsFile::open(file_or_index));
    c.index_entries();
    c.description_ = file_or_index.string();
    return c;
  }
  const std::string index_name = file_or_index.string();
  const SafetensorsIndex index = read_safetensors_index(file_or_index);
  for (const auto& shard : index.shards) c.add(SafetensorsFile::open(shard));
  c.index_entries();
  c.description_ = index_name + " (" + std::to_string(index.shards.size()) + " shards)";
  // The weight_map and the shards must agree both ways.
  std::unordered_set<std::string_view> listed;
  for (const auto& [tensor, k] : index.weight_map) {
    listed.insert(tensor);
    const Entry* e = c.find(tensor);
    if (!e || e->file != &c.files_[k])
      throw_data_error(index_name, "weight_map." + tensor,
                       "tensor is not in its shard " + c.files_[k].path() +
                           (e ? " (it is in " + e->file->path() + ")" : ""));
  }
  for (const Entry& e : c.entries_)
    if (!listed.contains(e.info->name))
      throw_data_error(index_name, "weight_map",
                       "tensor '" + e.info->name + "' of " + e.file->path() + " is not listed");
  return c;
}

SafetensorsCheckpoint SafetensorsCheckpoint::open(const std::vector<std::filesystem::path>& files) {
  if (files.size() == 1) return open(files.front());
  SafetensorsCheckpoint c;
  for (const auto& f : files) {
    if (is_safetensors_index(f)) throw_data_error(f.string(), "", "an index.json must be given alone");
    c.add(SafetensorsFile::open(f));
    c.description_ += (c.description_.empty() ? "" : ", ") + f.string();
  }
  c.index_entries();
  return c;
}

void SafetensorsCheckpoint::add(SafetensorsFile file) { files_.push_back(std::move(file)); }

void SafetensorsCheckpoint::index_entries() {
  entries_.clear();
  for (const SafetensorsFile& f : files_)
    for (const TensorInfo& t : f.tensors()) entries_.push_back(Entry{&f, &t});
  by_name_.resize(entries_.size());
  for (std::size_t i = 0; i < by_name_.size(); ++i) by_name_[i] = i;
  std::sort(by_name_.begin(), by_name_.end(),
            [&](std::size_t a, std::size_t b) { return entries_[a].info->name < entries_[b].info->name; });
  for (std::size_t i = 1; i < by_name_.size(); ++i) {
    const Entry& a = entries_[by_name_[i - 1]];
    const Entry& b = entries_[by_name_[i]];
    if (a.info->name == b.info->name)
      throw_data_error(b.file->path(), a.info->name, "tensor also in " + a.file->path());
  }
}

const SafetensorsCheckpoint::Entry* SafetensorsCheckpoint::find(std::string_view name) const {
  const auto it = std::lower_bound(
      by_name_.begin(), by_name_.end(), name,
      [&](std::size_t i, std::string_view n) { return std::string_view(entries_[i].info->name) < n; });
  if (it == by_name_.end() || entries_[*it].info->name != name) return nullptr;
  return &entries_[*it];
}

}  // namespace dmoe::model
