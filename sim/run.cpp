#include "sim/run.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "sim/error.hpp"
#include "sim/h5md_writer.hpp"
#include "sim/provenance.hpp"
#include "sim/simulation.hpp"

namespace vdwgran {
namespace {

using Clock = std::chrono::steady_clock;

std::string format_duration(double s) {
  char buf[64];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  return buf;
}

// Prints "step 1200000/100000000 (1.2%), 2.1e+05 steps/s, 48 ns/particle-step, ETA 7m53s"
// every few seconds once a run has lasted more than three.
class Progress {
 public:
  Progress(bool enabled, long first, long total, std::size_t n)
      : enabled_(enabled), first_(first), total_(total), n_(n), start_(Clock::now()), last_(start_) {}
  void report(long step) {
    if (!enabled_) return;
    auto now = Clock::now();
    double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 3.0 || std::chrono::duration<double>(now - last_).count() < 5.0) return;
    last_ = now;
    double rate = double(step - first_) / elapsed;
    double eta = rate > 0 ? double(total_ - step) / rate : 0;
    std::fprintf(stderr, "vdwgran: step %ld/%ld (%.1f%%), %.3g steps/s, %.1f ns/particle-step, ETA %s\n", step,
                 total_, 100.0 * double(step) / double(total_), rate, 1e9 / (rate * double(n_)),
                 format_duration(eta).c_str());
  }

 private:
  bool enabled_;
  long first_, total_;
  std::size_t n_;
  Clock::time_point start_, last_;
};

nlohmann::json thermo_json(const Thermo& t) {
  return {{"step", t.step},
          {"kinetic_energy", t.kinetic_energy},
          {"contact_energy", t.contact_energy},
          {"vdw_energy", t.vdw_energy},
          {"wall_work", t.wall_work},
          {"dissipated_energy", t.dissipated_energy},
          {"energy_balance_residual", t.balance_residual},
          {"collisions", t.collisions}};
}

}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  std::string tmp = path + ".tmp";
  int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw InputError("cannot write " + tmp + " (check the directory exists and is writable)");
  std::size_t done = 0;
  while (done < text.size()) {
    ssize_t w = ::write(fd, text.data() + done, text.size() - done);
    if (w <= 0) {
      ::close(fd);
      throw std::runtime_error("write to " + tmp + " failed");
    }
    done += std::size_t(w);
  }
  ::fsync(fd);
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + " to " + path);
}

void append_line(const std::string& path, const std::string& line) {
  int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) throw InputError("cannot append to " + path);
  std::string l = line + "\n";
  ssize_t w = ::write(fd, l.data(), l.size());  // one write with O_APPEND: lines never interleave
  ::close(fd);
  if (w != ssize_t(l.size())) throw std::runtime_error("append to " + path + " failed");
}

RunSummary run_in_directory(const Scene& scene, const RunOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(options.directory, ec);
  if (ec) throw InputError("cannot create run directory " + options.directory + ": " + ec.message());
  const std::string dir = options.directory;
  const std::string events = dir + "/events.jsonl";
  const std::string scene_hash = scene.hash();

  Simulation sim(scene);
  const Derived& dv = sim.derived();
  write_file_atomic(dir + "/scene.toml", scene.to_toml());

  nlohmann::json start = {{"event", "start"},        {"time", utc_now()},
                          {"scene_hash", scene_hash}, {"seed", scene.seed},
                          {"N", dv.n_particles},      {"steps", scene.steps},
                          {"dt", scene.dt}};
  for (const auto& [k, v] : provenance_table()) start[k] = v;
  start["git_dirty"] = build_dirty();
  start["threads"] = thread_count();
  append_line(events, start.dump());

  TrajectoryHeader header{std::size_t(dv.n_particles), {dv.box[0], dv.box[1], dv.box[2]}, scene.to_toml(),
                          scene_hash, dv.table(), provenance_table()};
  header.derived.push_back({"amplitude_d", scene.amplitude_d});
  header.derived.push_back({"frequency", scene.frequency});
  header.derived.push_back({"dt", scene.dt});
  TrajectoryWriter traj(dir + "/traj.h5", header);

  auto t0 = Clock::now();
  Progress progress(options.progress, 0, scene.steps, std::size_t(dv.n_particles));
  try {
    sim.check_state();
    traj.append_observables(sim.thermo());
    traj.append_frame(sim.state(), sim.time());
    traj.flush();
    for (long k = 0; k < scene.steps; ++k) {
      const long next = sim.state().step + 1;
      const bool thermo = next % scene.thermo_every == 0 || next == scene.steps;
      sim.step(thermo);
      if (thermo) {
        sim.check_state();
        traj.append_observables(sim.thermo());
      }
      if (next % scene.snapshot_every == 0 || next == scene.steps) {
        traj.append_frame(sim.state(), sim.time());
        traj.flush();
      }
      progress.report(next);
    }
    traj.finish();
  } catch (const SimulationError& e) {
    traj.flush();
    append_line(events, nlohmann::json({{"event", "error"}, {"time", utc_now()}, {"step", sim.state().step},
                                        {"message", e.what()}, {"exit", 3}})
                            .dump());
    throw;
  }

  RunSummary r;
  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.steps = scene.steps;
  r.state_hash = sim.state_hash();
  r.neighbour_builds = sim.neighbours().builds();
  r.ns_per_particle_step =
      scene.steps > 0 ? 1e9 * r.wall_seconds / (double(scene.steps) * double(dv.n_particles)) : 0.0;
  nlohmann::json end = {{"event", "end"},
                        {"time", utc_now()},
                        {"steps", r.steps},
                        {"wall_seconds", r.wall_seconds},
                        {"ns_per_particle_step", r.ns_per_particle_step},
                        {"threads", thread_count()},
                        {"neighbour_builds", r.neighbour_builds},
                        {"state_hash", r.state_hash},
                        {"final", thermo_json(sim.thermo())}};
  append_line(events, end.dump());
  return r;
}

}  // namespace vdwgran
