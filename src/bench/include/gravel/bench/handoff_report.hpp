// bench: the handoff stage's report as the keys of a JSON report — one list, shared by `gravel handoff
// --json` and the rows of `gravel accuracy handoff --json`, so the two always name and give the same
// figures.
#pragma once

#include "gravel/bench/report.hpp"
#include "gravel/handoff/pipeline.hpp"

namespace gravel::bench {

/// Adds every field of the report (counts, overlaps, M/P/L errors, KS distances, stage results, timings).
void add_handoff_report(BenchReport& out, const handoff::PipelineReport& r);

/// The ten heaviest SPH groups against the output's bodies, as a text table on stdout.
void print_handoff_spectrum(const handoff::PipelineReport& r);

}  // namespace gravel::bench
