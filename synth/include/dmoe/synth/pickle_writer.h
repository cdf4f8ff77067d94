// A streaming writer of Python pickle protocol 3, emitting the opcodes that
// CPython's pickle.Pickler(protocol=3) emits for the same objects: ints as
// BININT1/BININT2/BININT (LONG1 beyond 32 bits), floats as BINFLOAT, str as
// BINUNICODE, True/False/None, tuples of 0-3 items as EMPTY_TUPLE/TUPLE1-3
// (MARK ... TUPLE above), lists and dicts as EMPTY_LIST/EMPTY_DICT followed by
// batches of at most 1000 APPENDS/SETITEMS (single APPEND/SETITEM for a batch
// of one), and a memo PUT (BINPUT, LONG_BINPUT from index 256) after every
// str, tuple, list, dict and global. Equal strings are memoised once and
// referenced with BINGET/LONG_BINGET afterwards (as Python does for one
// shared string object).
//
// Containers are written as begin_*/end_* pairs; for lists and dicts the
// caller announces nothing in advance: the writer batches on the fly.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace dmoe::synth {

class PickleWriter {
 public:
  PickleWriter();  // writes PROTO 3

  void int_(std::int64_t v);
  void float_(double v);
  void bool_(bool v);
  void none();
  void str(std::string_view s);
  void bytes(std::string_view b);  // SHORT_BINBYTES / BINBYTES
  void global(std::string_view module, std::string_view name);

  void begin_tuple();
  void end_tuple();
  void begin_list();
  void end_list();
  void begin_dict();  // then key, value, key, value, ...
  void end_dict();

  // REDUCE (callable and args tuple already on the stack), BUILD (state on the stack).
  void reduce();
  void build();
  // A numpy object ndarray of shape (rows, cols) as ndarray.__reduce__ pickles
  // it: _reconstruct(ndarray, (0,), b'b'), then the state (1, shape,
  // dtype('O'), False, [...]) with the list left open for the rows*cols
  // elements in C order; end_object_array() closes the list, the state and BUILDs.
  void begin_object_array(std::size_t rows, std::size_t cols);
  void end_object_array();
  // STOP and return the stream. The writer is empty afterwards.
  std::string finish();

  std::size_t size() const { return out_.size(); }
  void reserve(std::size_t bytes) { out_.reserve(bytes); }

 private:
  struct Frame {
    char kind;                 // 't' tuple, 'l' list, 'd' dict
    std::size_t start;         // tuple: byte offset where its items begin
    int items = 0;             // items (dict: keys + values) since the last batch
    int total = 0;             // all items of a tuple
    std::size_t mark_pos = 0;  // list/dict: offset of the pending MARK of this batch
  };
  void before_item();
  void put_memo();
  void flush_batch(Frame& f, bool final);

  std::string out_;
  std::vector<Frame> stack_;
  std::uint32_t memo_ = 0;
  std::unordered_map<std::string, std::uint32_t> str_memo_;
};

}  // namespace dmoe::synth
