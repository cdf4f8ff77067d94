// Strict UTF-8 (RFC 3629): no overlong forms, no surrogates (U+D800..U+DFFF),
// nothing above U+10FFFF. The one decoder of the toolkit (the pickle decoder
// validates str payloads with it, the Python-JSON writer escapes with it).
#pragma once

#include <cstddef>
#include <string_view>

namespace dmoe {

inline constexpr char32_t kReplacementChar = 0xFFFD;

// The sequence at s[i]: its length (1 to 4) with the code point in `cp`, or 0
// when the bytes there are not a valid sequence (a bad lead or continuation
// byte, an overlong form, a surrogate, > U+10FFFF, or cut off by the end).
std::size_t utf8_decode(std::string_view s, std::size_t i, char32_t& cp) noexcept;

// The code point at s[i], advancing i past it; an invalid byte gives U+FFFD
// and advances by one (Python's errors="replace" for each bad byte).
char32_t utf8_next(std::string_view s, std::size_t& i) noexcept;

bool utf8_valid(std::string_view s) noexcept;

}  // namespace dmoe
