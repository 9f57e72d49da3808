// Reading what `vdwgran export` writes out: the frames of a vdwgran traj.h5 (positions,
// velocities, the walls) and the per-particle arrays of an analysis.h5 beside it. The only
// file of export/ that talks to HDF5 (through h5/h5.hpp); every problem is an InputError
// naming the file.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace vdwgran::exporting {

struct TrajectoryInfo {
  std::string path;
  std::size_t n_particles = 0, n_frames = 0;
  std::array<double, 3> box{};  // m
  std::array<bool, 3> periodic{};
  double diameter = 0;  // m
  std::vector<std::int64_t> steps;
  std::vector<double> times;  // s
  std::string scene_hash;     // "" when absent
  std::string walls_source;   // where the wall positions come from
};

// One frame in SI units, rows in particle-id order.
struct Frame {
  std::size_t index = 0;
  std::int64_t step = 0;
  double time = 0;
  double wall_bottom = 0, wall_top = 0;    // m
  std::vector<double> position, velocity;  // x0 y0 z0 x1 ...
};

class TrajectoryInput {
 public:
  explicit TrajectoryInput(const std::string& path);
  ~TrajectoryInput();
  TrajectoryInput(const TrajectoryInput&) = delete;
  TrajectoryInput& operator=(const TrajectoryInput&) = delete;

  const TrajectoryInfo& info() const { return info_; }
  Frame frame(std::size_t index) const;

 private:
  struct Handles;
  std::unique_ptr<Handles> h_;
  TrajectoryInfo info_;
  std::vector<std::array<double, 2>> walls_;  // per frame
};

// The per-particle results of the frame `vdwgran analyze` analysed last (/last_frame).
struct ParticleColumns {
  std::size_t frame = 0;  // the trajectory frame they belong to
  std::int64_t step = 0;
  std::vector<double> q6;
  std::vector<int> coordination, crystalline, cluster_label;
};

// Reads PATH's /last_frame; InputError when it is not an analysis of `trajectory` (another N,
// another scene hash, a frame the trajectory does not have at that step).
ParticleColumns read_particle_columns(const std::string& path, const TrajectoryInfo& trajectory);

}  // namespace vdwgran::exporting

namespace vdwgran::exporting {

// What a dataset is, for a file that names it without reading it (the XDMF sidecar): its
// dimensions and its numbers as XDMF spells them (NumberType Float | Int | UInt | Char |
// UChar, Precision in bytes). nullopt when FILE has no such dataset or it is not numeric.
struct DatasetShape {
  std::vector<std::size_t> dims;
  std::string number_type;
  std::size_t precision = 0;
};
std::optional<DatasetShape> dataset_shape(const std::string& file, const std::string& path);

}  // namespace vdwgran::exporting
