// The numbers measured once per analysed frame, each declared once in frame_metrics() with
// every output it has: the dataset /frames/NAME of analysis.h5, its key in summary.json's
// time_series, and its frame average (summary.json, and the /average group of analysis.h5).
// A new metric is its field (FrameMetrics in frame_analysis.hpp, or PhaseEvidence), the code
// in frame_analysis.cpp that measures it, and a row of the table.
#pragma once
#include <vector>

#include "analysis/report.hpp"

namespace vdwgran::analysis {

// How summary.json writes the values of a time series: as numbers or as integers.
enum FrameValueKind { kReal, kCount };

struct FrameMetric {
  const char* name;  // the dataset /frames/NAME (one double per frame) in analysis.h5
  const char* description;
  double (*of)(const FrameRecord& frame);  // its value on a frame
  FrameValueKind kind;
  const char* series;  // its key in summary.json time_series; nullptr: not in it
  // Where its frame average goes in summary.json, as a JSON pointer ("/crystalline_fraction/
  // overall"); nullptr: not averaged.
  const char* mean;
  bool average_attribute;  // its frame average is also an attribute NAME of /average
};

// Every frame metric, in the order the datasets of /frames are written.
const std::vector<FrameMetric>& frame_metrics();

}  // namespace vdwgran::analysis
