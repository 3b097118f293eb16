// core: stores that skip the cache, for passes bound by memory bandwidth. A plain store first reads the
// line it writes into; a non-temporal one (x86-64 MOVNTI) writes it without reading, so a copy of an
// array that is not in the cache moves a third less through memory. Elsewhere, plain copies.
#pragma once

#include <cstddef>
#include <cstring>

#if defined(__x86_64__)
#include <emmintrin.h>
#endif

namespace gravel {

/// Copies `bytes` (a multiple of 8; `to` 8-byte aligned) with non-temporal stores where there are any.
/// The stores are weakly ordered: the thread that made them calls fence_streaming_stores() before another
/// thread may read them (before the barrier at the end of its loop).
inline void copy_streaming(std::byte* to, const std::byte* from, std::size_t bytes) {
#if defined(__x86_64__)
  for (std::size_t at = 0; at < bytes; at += 8) {
    long long word;
    std::memcpy(&word, from + at, 8);
    _mm_stream_si64(reinterpret_cast<long long*>(to + at), word);
  }
#else
  std::memcpy(to, from, bytes);
#endif
}

inline void fence_streaming_stores() {
#if defined(__x86_64__)
  _mm_sfence();
#endif
}

}  // namespace gravel
