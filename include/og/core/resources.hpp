#pragma once
// This process: its memory use (for per-stage reports) and its executable.
#include <cstddef>
#include <filesystem>

namespace og {

/// Resident set size now, in bytes (0 where the system does not tell).
std::size_t residentBytes();

/// Peak resident set size since the process started or since the last successful
/// resetPeakResident(), in bytes (0 where the system does not tell).
std::size_t peakResidentBytes();

/// Starts a new peak window (Linux: /proc/self/clear_refs). Returns false when the system does
/// not allow it; peakResidentBytes() then stays the whole-process peak.
bool resetPeakResident();

/// Lets the allocator keep freed blocks of up to 32 MB for reuse instead of mapping fresh,
/// kernel-zeroed pages for each one (glibc: mmap threshold 32 MB, trim threshold 64 MB). Frame
/// decoding allocates several such buffers per frame; without this half of `build`'s time went
/// to page faults (3.3 → 1.7 s on a 400-frame scan, same peak memory). Process-wide: the CLI
/// calls it at start-up; programs using the library may. Returns false where unsupported.
bool reuseLargeAllocations();

/// The running executable (Linux: /proc/self/exe); empty where the system does not tell.
/// Installed data and plugins are found beside it, and `batch` runs it for every scan.
std::filesystem::path runningProgram();

}  // namespace og
