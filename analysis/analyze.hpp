// The `vdwgran analyze` use case: read an H5MD trajectory, analyse a range of frames, write
// analysis.h5 and summary.json next to it (or where asked). The command-line layer
// (app/analyze_command.cpp) only fills an AnalyzeRequest.
#pragma once
#include <optional>
#include <string>

#include "analysis/frame_analysis.hpp"
#include "analysis/report.hpp"

namespace vdwgran::analysis {

class H5mdReader;

struct FrameRange {
  std::size_t first = 0, last = 0;  // inclusive
};

// "FIRST:LAST" (inclusive frame indices; negative counts from the end, -1 is the last frame;
// an empty side means the first/last frame; a single number is one frame). The empty spec
// selects the second half of the trajectory (frames F/2 .. F-1), where a run is in steady
// state. Throws InputError for a malformed or out-of-range spec, naming `option`.
FrameRange parse_frame_range(const std::string& spec, std::size_t n_frames,
                             const std::string& option = "--frames");

// The frames whose averages make the run's result (phase label, histograms, g(r), means, q6
// peaks) within the analysed range: "FIRST:LAST" as for --frames, in trajectory indices; the
// empty spec takes the whole analysed range. Throws InputError (naming --average) when the
// window leaves the analysed range.
FrameRange parse_average_range(const std::string& spec, std::size_t n_frames, FrameRange analysed);

// Checks the options (InputError naming the option, its value and what is allowed).
void validate(const AnalysisOptions& options);

// Analyses frames range.first..range.last (every stride-th) of an open trajectory; positions
// are divided by diameter (same unit as the file's positions). The per-frame series and the
// nucleation time cover every analysed frame; the averages, the analysed frames within
// `average` (a window of `range`).
AnalysisReport analyze_trajectory(const H5mdReader& reader, const AnalysisOptions& options,
                                  FrameRange range, FrameRange average, std::size_t stride,
                                  double diameter, const std::string& diameter_source);

struct AnalyzeRequest {
  std::string input;    // TRAJ.h5 or a run directory holding traj.h5
  std::string output;   // "" (next to the input), a directory, or FILE.h5
  std::string summary;  // "" (summary.json beside the analysis file) or a path
  std::string frames;   // see parse_frame_range
  std::string average;  // see parse_average_range
  std::size_t stride = 1;
  std::optional<double> diameter;  // overrides /parameters/derived/diameter
  std::string group = "all";       // particle group under /particles
  AnalysisOptions options;
};

struct AnalyzeResult {
  std::string analysis_path, summary_path;
  AnalysisReport report;
};

// Runs the request and writes both files (each to a temporary name, then renamed).
AnalyzeResult run_analyze(const AnalyzeRequest& request);

}  // namespace vdwgran::analysis
