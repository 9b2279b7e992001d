// Whether this build runs under AddressSanitizer: its allocator keeps freed memory in a
// quarantine (256 MB by default), so peak-memory checks only mean something without it.
#pragma once

namespace furrow_test {

#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool under_address_sanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool under_address_sanitizer = true;
#else
inline constexpr bool under_address_sanitizer = false;
#endif
#else
inline constexpr bool under_address_sanitizer = false;
#endif

}  // namespace furrow_test
