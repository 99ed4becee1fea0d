#pragma once
// Memory use of this process, for per-stage reports.
#include <cstddef>

namespace og {

/// Resident set size now, in bytes (0 where the system does not tell).
std::size_t residentBytes();

/// Peak resident set size since the process started or since the last successful
/// resetPeakResident(), in bytes (0 where the system does not tell).
std::size_t peakResidentBytes();

/// Starts a new peak window (Linux: /proc/self/clear_refs). Returns false when the system does
/// not allow it; peakResidentBytes() then stays the whole-process peak.
bool resetPeakResident();

}  // namespace og
