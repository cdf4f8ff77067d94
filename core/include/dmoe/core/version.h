#pragma once

namespace dmoe {
// The toolkit version (CMake project version), recorded in every manifest.
const char* version();
}  // namespace dmoe
