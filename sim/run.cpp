#include "sim/run.hpp"

#include <pthread.h>
#include <pwd.h>
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>

#include "sim/checkpoint.hpp"
#include "sim/error.hpp"
#include "sim/guards.hpp"
#include "sim/hdf5_io.hpp"
#include "sim/observables.hpp"
#include "sim/params.hpp"
#include "sim/provenance.hpp"
#include "sim/simulation.hpp"

namespace vdwgran {
namespace {

using Clock = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void on_stop_signal(int signal_number) { g_stop_signal = signal_number; }

std::string format_duration(double s) {
  char buf[64];
  if (s < 60)
    std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600)
    std::snprintf(buf, sizeof buf, "%dm%02ds", int(s / 60), int(std::fmod(s, 60)));
  else
    std::snprintf(buf, sizeof buf, "%dh%02dm", int(s / 3600), int(std::fmod(s, 3600) / 60));
  return buf;
}

std::string g(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// Prints "step 1200000/100000000 (1.2%), 2.1e+05 steps/s, 48 ns/particle-step, ETA 7m53s"
// every few seconds once a run has lasted more than three.
class Progress {
 public:
  Progress(bool enabled, long first, long total, std::size_t n)
      : enabled_(enabled),
        first_(first),
        total_(total),
        n_(n),
        start_(Clock::now()),
        last_(start_) {}
  void report(long step) {
    if (!enabled_) return;
    auto now = Clock::now();
    double elapsed = std::chrono::duration<double>(now - start_).count();
    if (elapsed < 3.0 || std::chrono::duration<double>(now - last_).count() < 5.0) return;
    last_ = now;
    double rate = double(step - first_) / elapsed;
    double eta = rate > 0 ? double(total_ - step) / rate : 0;
    std::fprintf(stderr,
                 "vdwgran: step %ld/%ld (%.1f%%), %.3g steps/s, %.1f ns/particle-step, ETA %s\n",
                 step, total_, 100.0 * double(step) / double(total_), rate,
                 1e9 / (rate * double(n_)), format_duration(eta).c_str());
  }

 private:
  bool enabled_;
  long first_, total_;
  std::size_t n_;
  Clock::time_point start_, last_;
};

// The "final" totals of the end event: the step and the observables marked in_final.
nlohmann::json thermo_json(const Thermo& t) {
  nlohmann::json j = {{"step", t.step}};
  for (const Observable& o : kObservables)
    if (o.in_final) visit_value(o, t, [&](const auto& value) { j[o.name] = value; });
  return j;
}

// H5MD's author: who ran the program (VDWGRAN_AUTHOR, else the login name).
std::string author_name() {
  for (const char* var : {"VDWGRAN_AUTHOR", "USER", "LOGNAME"})
    if (const char* v = std::getenv(var); v && *v) return v;
  if (const passwd* pw = getpwuid(getuid()); pw && pw->pw_name) return pw->pw_name;
  return "unknown";
}

const char* signal_name(int s) {
  return s == SIGINT ? "SIGINT" : s == SIGTERM ? "SIGTERM" : "a signal";
}

// Accurate, not only stable (the parser refuses what is unstable): said on stderr and in
// events.jsonl, never silently.
std::vector<std::string> accuracy_warnings(const Scene& scene, const Derived& dv) {
  std::vector<std::string> out;
  const double per_contact = dv.contact_time_pair / scene.dt;
  if (per_contact < 50)
    out.push_back("run.dt = " + g(scene.dt) + " s resolves a pair contact (t_c = " +
                  g(dv.contact_time_pair) + " s) in only " + g(per_contact) +
                  " steps; below 50 the restitution is off by more than ~1e-3 (docs/MODEL.md, "
                  "\"Time integration\")");
  if (scene.vdw_model == vdw_model_of<VdwHamaker>()) {
    // A pair falling into the Hamaker well from the cutoff crosses the saturated core h0 at
    // v = sqrt(2 W / m_eff); the force jumps there and at contact, so dt must resolve h0 / v.
    const double v = std::sqrt(2.0 * dv.well_depth / dv.m_eff_pair);
    const double crossing_steps = scene.saturation / (v * scene.dt);
    if (crossing_steps < 30)
      out.push_back(
          "vdw.model = \"hamaker\" with run.dt = " + g(scene.dt) +
          " s: a pair captured from the cutoff crosses the saturated core h0 = " +
          g(scene.saturation) + " m in " + g(crossing_steps) + " steps (at " + g(v) +
          " m/s); the energy of a capture is then wrong by more than 1 percent (30 % at 1 step) "
          "(tests/sim/test_hard_cases.cpp); use run.dt <= " +
          g(scene.saturation / (30 * v)) + " s or the shifted law");
  }
  return out;
}

// The memory this process may use: the machine's, or less under a limit (ulimit -v, a cgroup).
double usable_memory_bytes() {
  double bytes = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
  for (int resource : {RLIMIT_AS, RLIMIT_DATA}) {
    rlimit limit{};
    if (getrlimit(resource, &limit) == 0 && limit.rlim_cur != RLIM_INFINITY)
      bytes = std::min(bytes, double(limit.rlim_cur));
  }
  if (std::FILE* f = std::fopen("/sys/fs/cgroup/memory.max", "r")) {
    double cgroup = 0;
    if (std::fscanf(f, "%lf", &cgroup) == 1 && cgroup > 0) bytes = std::min(bytes, cgroup);
    std::fclose(f);
  }
  return bytes;
}

// Refuses a scene that cannot fit before anything is allocated (a bad_alloc after minutes).
void check_memory(const Scene& scene) {
  const double need = memory_estimate_bytes(scene), have = usable_memory_bytes();
  if (need <= have) return;
  const long n = particle_count(scene);
  const bool cells = neighbour_cells(scene) * 8 > double(n) * 1024;
  const std::string key = cells               ? "box.size_d"
                          : scene.count_given ? "particles.count"
                                              : "particles.filling_fraction";
  throw InputError("scene " + scene.source + ": " + key + " gives N = " + std::to_string(n) +
                   " particles and " + g(neighbour_cells(scene)) +
                   " neighbour cells, which need about " + g(need) +
                   " bytes of memory; this process may use " + g(have) +
                   " (the machine's memory, or its ulimit -v / cgroup limit): use a smaller box or "
                   "fewer particles");
}

class RunDirectory {
 public:
  RunDirectory(const Scene& scene, const RunOptions& options)
      : scene_(scene),
        options_(options),
        dir_(options.directory),
        events_(dir_ + "/events.jsonl"),
        checkpoint_(dir_ + "/checkpoint.h5"),
        traj_(dir_ + "/traj.h5") {}

  RunSummary run();

 private:
  RunSummary simulate();
  [[noreturn]] void write_failed(const OutputError& e);
  void start_fresh();
  bool start_resumed();  // false: the checkpoint is already at the last step
  void check_scene_file() const;
  void save_checkpoint(const char* reason);
  // The current state as a trajectory frame, with the walls where the drive has them.
  void append_frame() {
    const WallState w = Drive(scene_).at(sim_->time());
    traj_writer_->append_frame(sim_->state(), sim_->time(), w.z_bottom, w.z_top);
  }
  int stop_signal(long step) const {
    return options_.stop_requested ? options_.stop_requested(step) : int(g_stop_signal);
  }
  [[noreturn]] void interrupted(int signal_number);
  nlohmann::json provenance_event(const char* kind) const;

  const Scene& scene_;
  const RunOptions& options_;
  const std::string dir_, events_, checkpoint_, traj_;
  std::unique_ptr<Simulation> sim_;
  std::unique_ptr<TrajectoryWriter> traj_writer_;
  GuardLimits limits_{};
  long first_step_ = 0, last_checkpoint_ = -1;
};

nlohmann::json RunDirectory::provenance_event(const char* kind) const {
  const Derived& dv = sim_->derived();
  nlohmann::json e = {
      {"event", kind},       {"time", utc_now()},         {"scene_hash", scene_.hash()},
      {"seed", scene_.seed}, {"N", dv.n_particles},       {"steps", scene_.steps},
      {"dt", scene_.dt},     {"step", sim_->state().step}};
  for (const auto& [k, v] : provenance_table()) e[k] = v;
  e["git_dirty"] = build_dirty();
  e["threads"] = thread_count();
  return e;
}

void RunDirectory::start_fresh() {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(checkpoint_, ec))
    throw InputError("run directory " + dir_ +
                     " already holds a run (checkpoint.h5): continue it with --resume, "
                     "or give a new directory (nothing was changed)");
  check_memory(scene_);
  sim_ = std::make_unique<Simulation>(scene_);
  limits_ = guard_limits(sim_->derived());
  try {
    check_physical_state(*sim_, limits_);
  } catch (const SimulationError& e) {
    throw InputError("scene " + scene_.source + ": the initial state is not valid: " + e.what());
  }
  write_file_atomic(dir_ + "/scene.toml", scene_.to_toml());
  append_line(events_, provenance_event("start").dump());

  const Derived& dv = sim_->derived();
  TrajectoryHeader header;
  header.n_particles = std::size_t(dv.n_particles);
  for (int k = 0; k < 3; ++k) header.box[k] = dv.box[k];
  header.diameter = dv.diameter, header.mass = dv.mass;
  header.scene_toml = scene_.to_toml(), header.scene_hash = scene_.hash();
  header.derived = dv.table(), header.provenance = provenance_table();
  header.author_name = author_name();
  if (const char* email = std::getenv("VDWGRAN_AUTHOR_EMAIL")) header.author_email = email;
  header.derived.push_back({"amplitude_d", scene_.amplitude_d});
  header.derived.push_back({"frequency", scene_.frequency});
  header.derived.push_back({"dt", scene_.dt});
  traj_writer_ = std::make_unique<TrajectoryWriter>(traj_, header);
  traj_writer_->append_observables(sim_->thermo());
  append_frame();
  save_checkpoint("start");
}

// RUNDIR/scene.toml describes the data of the directory: an edited one is refused on
// --resume (the run continues with the checkpoint's scene, not the edit), a missing one is
// written again.
void RunDirectory::check_scene_file() const {
  const std::string path = dir_ + "/scene.toml";
  if (!std::filesystem::exists(path)) {
    write_file_atomic(path, scene_.to_toml());
    return;
  }
  std::string differences;
  try {
    const Scene on_disk = load_scene(path);
    if (on_disk.hash() == scene_.hash()) return;
    for (const auto& d : scene_differences(scene_.canonical_json(), on_disk.canonical_json()))
      differences += "\n  " + d;
  } catch (const InputError& e) {
    differences = std::string("\n  ") + e.what();
  }
  throw InputError(
      "--resume: " + path +
      " is not the scene of this run (edited after it started; run -> file):" + differences +
      "\nthe run continues only with the scene it started with: put the file back (delete it and "
      "--resume writes it again), or start a new run directory for the new scene (nothing was "
      "changed)");
}

bool RunDirectory::start_resumed() {
  check_memory(scene_);
  const Checkpoint c = read_checkpoint_file(checkpoint_);
  sim_ = std::make_unique<Simulation>(restore(c, scene_, checkpoint_));
  limits_ = guard_limits(sim_->derived());
  first_step_ = last_checkpoint_ = c.step();
  check_scene_file();
  traj_writer_ = TrajectoryWriter::resume(traj_, c.step());
  nlohmann::json e = provenance_event("resume");
  e["from_step"] = c.step();
  append_line(events_, e.dump());
  return c.step() < scene_.steps;
}

// The trajectory first (so that traj.h5 always reaches at least the checkpoint's step), then
// the checkpoint, each by rename.
void RunDirectory::save_checkpoint(const char* reason) {
  const long step = sim_->state().step;
  traj_writer_->commit(step);
  write_checkpoint_file(checkpoint_, capture(*sim_, scene_));
  last_checkpoint_ = step;
  append_line(
      events_,
      nlohmann::json(
          {{"event", "checkpoint"}, {"time", utc_now()}, {"step", step}, {"reason", reason}})
          .dump());
}

void RunDirectory::interrupted(int signal_number) {
  const long step = sim_->state().step;
  append_line(events_, nlohmann::json({{"event", "interrupted"},
                                       {"time", utc_now()},
                                       {"step", step},
                                       {"signal", signal_name(signal_number)},
                                       {"exit", 128 + signal_number}})
                           .dump());
  throw RunInterrupted(signal_number, step,
                       std::string("interrupted by ") + signal_name(signal_number) + " at step " +
                           std::to_string(step) + "; checkpoint written to " + checkpoint_ +
                           ", continue with --resume");
}

RunSummary RunDirectory::run() {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw InputError("-o " + dir_ + ": cannot create the run directory: " + ec.message());
  if (!fs::is_directory(dir_, ec))
    throw InputError("-o " + dir_ +
                     ": not a directory (a run directory is expected; nothing was changed)");
  try {
    return simulate();
  } catch (const OutputError& e) {
    write_failed(e);
  }
}

// A file could not be written (full disk, read-only): the partial files go, the last
// checkpoint and the trajectory up to it stay, so that --resume continues bit-identically
// once there is room.
void RunDirectory::write_failed(const OutputError& e) {
  traj_writer_.reset();  // closes traj.h5.part (a close that fails again is ignored here)
  for (const std::string& f :
       {traj_ + ".part", traj_ + ".tmp", checkpoint_ + ".tmp", dir_ + "/scene.toml.tmp"})
    std::remove(f.c_str());
  const std::string next =
      last_checkpoint_ >= 0 ? "; the last checkpoint is step " + std::to_string(last_checkpoint_) +
                                  " in " + checkpoint_ + ": make room and continue with --resume"
                            : "; nothing to continue from: make room and run again";
  const std::string message = std::string(e.what()) + next;
  try {
    append_line(events_, nlohmann::json({{"event", "error"},
                                         {"time", utc_now()},
                                         {"step", sim_ ? sim_->state().step : 0L},
                                         {"message", message},
                                         {"last_checkpoint", last_checkpoint_},
                                         {"exit", 2}})
                             .dump());
  } catch (const OutputError&) {  // the disk is full for events.jsonl too: the message says it all
  }
  throw OutputError(message);
}

RunSummary RunDirectory::simulate() {
  RunSummary r;
  if (options_.resume) {
    if (!start_resumed()) {
      traj_writer_->finish(scene_.steps);  // traj.h5 was complete already: the same content again
      r.already_complete = true;
      r.steps = scene_.steps;
      r.first_step = scene_.steps;
      r.state_hash = sim_->state_hash();
      r.neighbour_builds = sim_->neighbours().builds();
      return r;
    }
  } else {
    start_fresh();
  }
  for (const auto& w : accuracy_warnings(scene_, sim_->derived())) {
    std::fprintf(stderr, "vdwgran: warning: %s\n", w.c_str());
    append_line(events_,
                nlohmann::json({{"event", "warning"}, {"time", utc_now()}, {"message", w}}).dump());
  }

  const auto t0 = Clock::now();
  Progress progress(options_.progress, first_step_, scene_.steps, sim_->state().size());
  try {
    if (int sig = stop_signal(sim_->state().step)) interrupted(sig);  // caught while starting up
    while (sim_->state().step < scene_.steps) {
      const long next = sim_->state().step + 1;
      const bool last = next == scene_.steps;
      const bool thermo = next % scene_.thermo_every == 0 || last;
      const bool frame = next % scene_.snapshot_every == 0 || last;
      const bool periodic = next % scene_.checkpoint_every == 0 && !last;
      sim_->step(thermo);
      const int sig = stop_signal(next);
      // Nothing is written that has not passed the guards.
      if (thermo || frame || periodic || sig) check_physical_state(*sim_, limits_);
      if (thermo) traj_writer_->append_observables(sim_->thermo());
      if (frame) append_frame();
      if (periodic || sig)
        save_checkpoint(sig ? signal_name(sig) : "periodic");
      else if (frame && !last)
        traj_writer_->commit(next);
      if (sig) interrupted(sig);
      progress.report(next);
    }
    traj_writer_->finish(scene_.steps);
    // The final state, so that --resume of a finished run knows it is finished.
    write_checkpoint_file(checkpoint_, capture(*sim_, scene_));
    last_checkpoint_ = scene_.steps;
    append_line(events_, nlohmann::json({{"event", "checkpoint"},
                                         {"time", utc_now()},
                                         {"step", scene_.steps},
                                         {"reason", "end"}})
                             .dump());
  } catch (const SimulationError& e) {
    long traj_last = -1;
    try {
      traj_last = trajectory_progress(traj_).first;
    } catch (const InputError&) {
    }
    const std::string message = std::string(e.what()) +
                                ". The run stopped; the last good checkpoint is step " +
                                std::to_string(last_checkpoint_) + " in " + checkpoint_ + ", and " +
                                traj_ + " holds the rows up to step " + std::to_string(traj_last);
    append_line(events_, nlohmann::json({{"event", "error"},
                                         {"time", utc_now()},
                                         {"step", sim_->state().step},
                                         {"message", message},
                                         {"last_checkpoint", last_checkpoint_},
                                         {"exit", 3}})
                             .dump());
    throw SimulationError(message);
  }

  r.wall_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  r.steps = scene_.steps;
  r.first_step = first_step_;
  r.state_hash = sim_->state_hash();
  r.neighbour_builds = sim_->neighbours().builds();
  const double done = double(scene_.steps - first_step_);
  r.ns_per_particle_step =
      done > 0 ? 1e9 * r.wall_seconds / (done * double(sim_->state().size())) : 0.0;
  nlohmann::json end = {{"event", "end"},
                        {"time", utc_now()},
                        {"steps", r.steps},
                        {"resumed_from", first_step_},
                        {"wall_seconds", r.wall_seconds},
                        {"ns_per_particle_step", r.ns_per_particle_step},
                        {"threads", thread_count()},
                        {"neighbour_builds", r.neighbour_builds},
                        {"state_hash", r.state_hash},
                        {"final", thermo_json(sim_->thermo())}};
  append_line(events_, end.dump());
  return r;
}

}  // namespace

RunSummary run_in_directory(const Scene& scene, const RunOptions& options) {
  RunDirectory run(scene, options);
  return run.run();
}

namespace {
void mask_stop_signals(int how) {
  sigset_t stops;
  sigemptyset(&stops);
  sigaddset(&stops, SIGINT);
  sigaddset(&stops, SIGTERM);
  pthread_sigmask(how, &stops, nullptr);
}
}  // namespace

void hold_stop_signals() { mask_stop_signals(SIG_BLOCK); }

void release_stop_signals() { mask_stop_signals(SIG_UNBLOCK); }

void install_stop_handlers() {
  struct sigaction action {};
  action.sa_handler = on_stop_signal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;  // file writes in progress resume; the loop polls the flag
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  release_stop_signals();
}

}  // namespace vdwgran
