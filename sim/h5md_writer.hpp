// The trajectory file, H5MD 1.1 (CONTRACT.md "Run directory"). The only file of sim/ that
// talks to HDF5. It writes to PATH.part and renames it to PATH when finished, so a killed
// run never leaves a half file under the final name.
#pragma once
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "sim/simulation.hpp"
#include "sim/state.hpp"

namespace vdwgran {

struct TrajectoryHeader {
  std::size_t n_particles;
  double box[3];  // m
  std::string scene_toml, scene_hash;
  std::vector<std::pair<std::string, double>> derived;
  std::vector<std::pair<std::string, std::string>> provenance;
};

class TrajectoryWriter {
 public:
  TrajectoryWriter(const std::string& path, const TrajectoryHeader& header);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  void append_frame(const State& s, double time);
  void append_observables(const Thermo& t);
  void flush();
  // Closes the file and renames PATH.part to PATH.
  void finish();
  const std::string& part_path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace vdwgran
