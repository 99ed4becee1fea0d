#pragma once
// The libdeflate decompressor of the calling thread (.npz members, PNG image data).
#include <libdeflate.h>

#include <memory>

namespace og::detail {

/// Allocated on a thread's first call, freed when the thread ends; nullptr when out of memory.
inline libdeflate_decompressor* threadDecompressor() {
  struct Free {
    void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
  };
  thread_local std::unique_ptr<libdeflate_decompressor, Free> decompressor(
      libdeflate_alloc_decompressor());
  return decompressor.get();
}

}  // namespace og::detail
