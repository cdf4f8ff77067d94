// Python's repr() of a decoded pickle value, for the tests that compare the
// safe decoder with what python3 prints (tests/dataset). Built only into the
// dataset tests; the library never needs it.
#pragma once

#include <cstddef>
#include <string>

#include "dmoe/dataset/pickle.h"

namespace dmoe::test {

// Cycles print as [...] / {...}; nesting beyond max_depth as "...".
std::string py_repr(const dataset::PickleDoc& doc, dataset::PyValue v,
                    std::size_t max_depth = dataset::PickleLimits{}.max_depth);

}  // namespace dmoe::test
