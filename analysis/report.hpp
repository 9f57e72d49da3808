// The result of analysing a trajectory: what analysis.h5 and summary.json are written from.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "analysis/frame_analysis.hpp"
#include "analysis/histogram.hpp"
#include "analysis/rdf.hpp"

namespace vdwgran::analysis {

inline constexpr int kSchemaVersion = 1;

struct FrameRecord {
  std::size_t index = 0;  // in the trajectory
  std::int64_t step = 0;
  std::optional<double> time;  // s
  FrameMetrics metrics;
  PhaseEvidence evidence;
  PhaseDecision phase;
  FrameHistograms histograms;
  double seconds = 0.0;  // wall time of analyze_frame
};

struct AnalysisReport {
  std::string input_path;
  std::optional<std::string> scene_hash;
  std::string creator;  // /h5md/creator name and version
  double diameter_m = 0.0;
  std::string diameter_source;  // "file" (/parameters/derived) or "command line"
  std::size_t n_particles = 0;
  std::size_t n_frames_in_file = 0;
  Box box;  // in units of d (last analysed frame)
  std::array<std::string, 3> boundary;
  std::map<std::string, double> derived;  // /parameters/derived scalars, as stored
  AnalysisOptions options;
  double rdf_r_max_used = 0.0;                  // d, after the box limits
  std::size_t first = 0, last = 0, stride = 1;  // last: the last frame analysed
  std::vector<FrameRecord> frames;

  // Averages over the analysed frames average_first..average_last (--average; default all of
  // them, average_count frames): histograms as densities, the x profile as filling fraction.
  std::size_t average_first = 0, average_last = 0, average_count = 0;
  std::vector<double> q6, q6_dense, q4, q4_dense, z, z_dense, z_crystalline;
  std::vector<double> x_profile, x_profile_centred, x_bin_centres_d;
  Rdf rdf;
  std::vector<Peak> q6_peaks_dense, q6_peaks_all;
  std::string phase;  // the most frequent label of the averaged frames (ties: latest)
  std::map<std::string, int> phase_counts;
  // The frame average of each metric that has one (frame_metrics.hpp), by its name.
  std::map<std::string, double> mean;
  // The first analysed frame whose largest solid cluster holds >= options.nucleus_size.
  std::optional<std::size_t> nucleation_frame;
  std::optional<std::int64_t> nucleation_step;
  std::optional<double> nucleation_time;  // s; none when the file has no time either
  // Growth: the least-squares slope of the crystalline fraction of N against time over the
  // analysed frames from the nucleation frame on (at least 3 with a time; else none).
  std::optional<double> growth_rate_per_s;
  std::size_t growth_frames = 0;

  FrameAnalysis last_frame;  // per-particle arrays of the last analysed frame
  double median_frame_seconds = 0.0;
};

}  // namespace vdwgran::analysis
