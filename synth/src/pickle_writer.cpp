#include "dmoe/synth/pickle_writer.h"

#include <bit>
#include <cstring>

#include "dmoe/core/error.h"

namespace dmoe::synth {
namespace {
// Opcodes (CPython Lib/pickle.py).
constexpr char kMark = '(', kStop = '.', kBinInt = 'J', kBinInt1 = 'K', kBinInt2 = 'M', kNone = 'N',
               kBinUnicode = 'X', kAppend = 'a', kAppends = 'e', kBuild = 'b', kGlobal = 'c',
               kEmptyDict = '}', kBinGet = 'h', kLongBinGet = 'j', kEmptyList = ']', kBinPut = 'q',
               kLongBinPut = 'r', kReduce = 'R', kSetItem = 's', kSetItems = 'u', kTuple = 't',
               kEmptyTuple = ')', kBinFloat = 'G', kShortBinBytes = 'C', kBinBytes = 'B';
constexpr unsigned char kProto = 0x80, kTuple1 = 0x85, kTuple2 = 0x86, kTuple3 = 0x87, kNewTrue = 0x88,
                        kNewFalse = 0x89, kLong1 = 0x8a;
constexpr int kBatch = 1000;  // pickle._BATCHSIZE

void put_le32(std::string& out, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
}  // namespace

PickleWriter::PickleWriter() {
  out_.reserve(1 << 16);
  out_.push_back(static_cast<char>(kProto));
  out_.push_back(3);
}

void PickleWriter::put_memo() {
  const std::uint32_t idx = memo_++;
  if (idx < 256) {
    const char b[2] = {kBinPut, static_cast<char>(idx)};
    out_.append(b, 2);
  } else {
    const char b[5] = {kLongBinPut, static_cast<char>(idx & 0xff), static_cast<char>((idx >> 8) & 0xff),
                       static_cast<char>((idx >> 16) & 0xff), static_cast<char>((idx >> 24) & 0xff)};
    out_.append(b, 5);
  }
}

void PickleWriter::before_item() {
  if (stack_.empty()) return;
  Frame& f = stack_.back();
  if (f.kind == 't') {
    ++f.total;
    return;
  }
  const int per_batch = f.kind == 'l' ? kBatch : 2 * kBatch;
  const int second_item = f.kind == 'l' ? 1 : 2;  // the item that makes the batch "more than one"
  if (f.items == per_batch) {
    out_.push_back(f.kind == 'l' ? kAppends : kSetItems);
    f.items = 0;
  }
  if (f.items == 0) f.mark_pos = out_.size();
  if (f.items == second_item) out_.insert(out_.begin() + static_cast<std::ptrdiff_t>(f.mark_pos), kMark);
  ++f.items;
}

void PickleWriter::int_(std::int64_t v) {
  before_item();
  if (v >= 0 && v <= 0xff) {
    out_.push_back(kBinInt1);
    out_.push_back(static_cast<char>(v));
  } else if (v >= 0 && v <= 0xffff) {
    out_.push_back(kBinInt2);
    out_.push_back(static_cast<char>(v & 0xff));
    out_.push_back(static_cast<char>((v >> 8) & 0xff));
  } else if (v >= -0x80000000LL && v <= 0x7fffffffLL) {
    out_.push_back(kBinInt);
    put_le32(out_, static_cast<std::uint32_t>(static_cast<std::int32_t>(v)));
  } else {
    // LONG1: little-endian two's complement, minimal length.
    std::string bytes;
    std::int64_t x = v;
    for (int i = 0; i < 8; ++i)
      bytes.push_back(static_cast<char>((static_cast<std::uint64_t>(x) >> (8 * i)) & 0xff));
    while (bytes.size() > 1) {
      const auto last = static_cast<unsigned char>(bytes.back());
      const auto prev = static_cast<unsigned char>(bytes[bytes.size() - 2]);
      if ((last == 0x00 && !(prev & 0x80)) || (last == 0xff && (prev & 0x80)))
        bytes.pop_back();
      else
        break;
    }
    out_.push_back(static_cast<char>(kLong1));
    out_.push_back(static_cast<char>(bytes.size()));
    out_ += bytes;
  }
}

void PickleWriter::float_(double v) {
  before_item();
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  char b[9];
  b[0] = kBinFloat;
  for (int i = 0; i < 8; ++i) b[1 + i] = static_cast<char>((bits >> (8 * (7 - i))) & 0xff);  // big-endian
  out_.append(b, 9);
}

void PickleWriter::bool_(bool v) {
  before_item();
  out_.push_back(static_cast<char>(v ? kNewTrue : kNewFalse));
}

void PickleWriter::none() {
  before_item();
  out_.push_back(kNone);
}

void PickleWriter::str(std::string_view s) {
  before_item();
  auto it = str_memo_.find(std::string(s));
  if (it != str_memo_.end()) {
    if (it->second < 256) {
      out_.push_back(kBinGet);
      out_.push_back(static_cast<char>(it->second));
    } else {
      out_.push_back(kLongBinGet);
      put_le32(out_, it->second);
    }
    return;
  }
  out_.push_back(kBinUnicode);
  put_le32(out_, static_cast<std::uint32_t>(s.size()));
  out_.append(s);
  str_memo_.emplace(std::string(s), memo_);
  put_memo();
}

void PickleWriter::bytes(std::string_view b) {
  before_item();
  if (b.size() <= 0xff) {
    out_.push_back(kShortBinBytes);
    out_.push_back(static_cast<char>(b.size()));
  } else {
    out_.push_back(kBinBytes);
    put_le32(out_, static_cast<std::uint32_t>(b.size()));
  }
  out_.append(b);
  put_memo();
}

void PickleWriter::global(std::string_view module, std::string_view name) {
  before_item();
  out_.push_back(kGlobal);
  out_.append(module);
  out_.push_back('\n');
  out_.append(name);
  out_.push_back('\n');
  put_memo();
}

void PickleWriter::begin_tuple() {
  before_item();
  stack_.push_back(Frame{'t', out_.size()});
}

void PickleWriter::end_tuple() {
  if (stack_.empty() || stack_.back().kind != 't')
    throw Error(ExitCode::kSoftware, "", "pickle", "end_tuple without begin_tuple");
  const Frame f = stack_.back();
  stack_.pop_back();
  switch (f.total) {
    case 0:
      out_.push_back(kEmptyTuple);
      return;  // not memoised (pickle.save_tuple)
    case 1:
      out_.push_back(static_cast<char>(kTuple1));
      break;
    case 2:
      out_.push_back(static_cast<char>(kTuple2));
      break;
    case 3:
      out_.push_back(static_cast<char>(kTuple3));
      break;
    default:
      out_.insert(out_.begin() + static_cast<std::ptrdiff_t>(f.start), kMark);
      out_.push_back(kTuple);
  }
  put_memo();
}

void PickleWriter::begin_list() {
  before_item();
  out_.push_back(kEmptyList);
  put_memo();
  stack_.push_back(Frame{'l', 0});
}

void PickleWriter::begin_dict() {
  before_item();
  out_.push_back(kEmptyDict);
  put_memo();
  stack_.push_back(Frame{'d', 0});
}

void PickleWriter::flush_batch(Frame& f, bool final) {
  (void) final;
  const int one = f.kind == 'l' ? 1 : 2;
  if (f.items > one)
    out_.push_back(f.kind == 'l' ? kAppends : kSetItems);
  else if (f.items == one)
    out_.push_back(f.kind == 'l' ? kAppend : kSetItem);
  f.items = 0;
}

void PickleWriter::end_list() {
  if (stack_.empty() || stack_.back().kind != 'l')
    throw Error(ExitCode::kSoftware, "", "pickle", "end_list without begin_list");
  flush_batch(stack_.back(), true);
  stack_.pop_back();
}

void PickleWriter::end_dict() {
  if (stack_.empty() || stack_.back().kind != 'd')
    throw Error(ExitCode::kSoftware, "", "pickle", "end_dict without begin_dict");
  if (stack_.back().items % 2 != 0) throw Error(ExitCode::kSoftware, "", "pickle", "dict key without value");
  flush_batch(stack_.back(), true);
  stack_.pop_back();
}

void PickleWriter::reduce() {
  // The callable and the argument tuple were pushed as two items of the
  // enclosing container; REDUCE folds them into one.
  if (!stack_.empty()) {
    Frame& f = stack_.back();
    if (f.kind == 't')
      --f.total;
    else
      --f.items;
  }
  out_.push_back(kReduce);
  put_memo();
}

void PickleWriter::build() {
  if (!stack_.empty()) {
    Frame& f = stack_.back();
    if (f.kind == 't')
      --f.total;
    else
      --f.items;
  }
  out_.push_back(kBuild);
}

std::string PickleWriter::finish() {
  if (!stack_.empty()) throw Error(ExitCode::kSoftware, "", "pickle", "unclosed container");
  out_.push_back(kStop);
  std::string r;
  r.swap(out_);
  str_memo_.clear();
  memo_ = 0;
  return r;
}

void PickleWriter::begin_object_array(std::size_t rows, std::size_t cols) {
  global("numpy.core.multiarray", "_reconstruct");
  begin_tuple();
  global("numpy", "ndarray");
  begin_tuple();
  int_(0);
  end_tuple();
  bytes("b");
  end_tuple();
  reduce();
  begin_tuple();  // state
  int_(1);
  begin_tuple();
  int_(static_cast<std::int64_t>(rows));
  int_(static_cast<std::int64_t>(cols));
  end_tuple();
  global("numpy", "dtype");
  begin_tuple();
  str("O8");
  bool_(false);
  bool_(true);
  end_tuple();
  reduce();
  begin_tuple();  // dtype state: (3, '|', None, None, None, -1, -1, 63)
  int_(3);
  str("|");
  none();
  none();
  none();
  int_(-1);
  int_(-1);
  int_(63);
  end_tuple();
  build();
  bool_(false);  // is_fortran
  begin_list();
}

void PickleWriter::end_object_array() {
  end_list();
  end_tuple();
  build();
}

}  // namespace dmoe::synth
