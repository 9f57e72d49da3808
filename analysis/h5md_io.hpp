// Reading H5MD 1.x trajectories and writing analysis.h5: the only file of the analysis that
// talks to HDF5 (through h5/h5.hpp). Every problem with the input is a vdwgran::InputError naming
// the file, the object, what was found and what is allowed.
#pragma once
#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "analysis/report.hpp"

namespace vdwgran::analysis {

struct TrajectoryHeader {
  std::string path;
  std::string group;  // particle group, "all" by default
  std::size_t n_frames = 0, n_particles = 0;
  std::vector<std::int64_t> steps;
  std::vector<double> times;  // empty when the file has no time
  std::array<std::string, 3> boundary;
  std::array<bool, 3> periodic{};
  bool box_time_dependent = false;
  std::string position_unit;         // the unit attribute of position/value, "" if absent
  std::optional<double> diameter_m;  // /parameters/derived diameter
  std::optional<std::string> scene_hash;
  std::map<std::string, double> derived;  // numeric scalar attributes of /parameters/derived
  std::string creator;
};

class H5mdReader {
 public:
  explicit H5mdReader(const std::string& path, const std::string& group = "all");
  ~H5mdReader();
  H5mdReader(const H5mdReader&) = delete;
  H5mdReader& operator=(const H5mdReader&) = delete;

  const TrajectoryHeader& header() const { return header_; }
  // Positions of one frame as stored (x0 y0 z0 x1 ...), N*3 values.
  std::vector<double> positions(std::size_t frame) const;
  // Box edge lengths at that frame, as stored.
  std::array<double, 3> edges(std::size_t frame) const;

 private:
  struct Handles;
  std::unique_ptr<Handles> h_;
  TrajectoryHeader header_;
};

// True when path is an HDF5 file written by write_analysis_h5 (root attribute creator
// "vdwgran analyze"): the only kind of existing file an analysis may replace.
bool is_analysis_file(const std::string& path);

// Writes the report to path (callers write to a temporary name and rename).
void write_analysis_h5(const std::string& path, const AnalysisReport& report);

}  // namespace vdwgran::analysis
