// The vdwgran driver: turns argv into library calls (STYLE.md "a library plus a thin driver").
#include <omp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <new>

#include "app/analyze_command.hpp"
#include "app/export_command.hpp"
#include "app/info_command.hpp"
#include "sim/error.hpp"
#include "sim/provenance.hpp"
#include "sim/run.hpp"
#include "sim/scene.hpp"

namespace {

constexpr int kMaxThreads = 1024;

struct RunArgs {
  std::string scene, out;
  std::vector<std::string> overrides;
  int threads = 0;
  bool resume = false, quiet = false;
};

void add_run_command(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "simulate a scene into a run directory");
  cmd->add_option("scene", a->scene, "scene file (TOML)")->required();
  cmd->add_option("-o,--output", a->out, "run directory (created if missing)")->required();
  cmd->add_option("--set", a->overrides,
                  "override one scene key, e.g. --set drive.amplitude_d=0.5");
  cmd->add_option("--threads", a->threads, "OpenMP threads (default: OMP_NUM_THREADS or all cores)")
      ->check(CLI::Range(1, kMaxThreads));
  cmd->add_flag(
      "--resume", a->resume,
      "continue from RUNDIR/checkpoint.h5 (same scene and --set; the result is bit-identical)");
  cmd->add_flag("-q,--quiet", a->quiet, "no progress line");
  cmd->callback([a] {
    if (a->threads > 0)
      omp_set_num_threads(a->threads);
    else if (omp_get_max_threads() > kMaxThreads)  // OMP_NUM_THREADS takes the bound of --threads
      throw vdwgran::InputError(
          "OMP_NUM_THREADS=" +
          std::string(std::getenv("OMP_NUM_THREADS") ? std::getenv("OMP_NUM_THREADS") : "?") +
          " asks for " + std::to_string(omp_get_max_threads()) + " threads (allowed: 1 to " +
          std::to_string(kMaxThreads) + ", as --threads)");
    vdwgran::Scene scene = vdwgran::load_scene(a->scene, a->overrides);
    vdwgran::install_stop_handlers();
    vdwgran::RunOptions options;
    options.directory = a->out;
    options.progress = !a->quiet;
    options.resume = a->resume;
    vdwgran::RunSummary r = vdwgran::run_in_directory(scene, options);
    if (r.already_complete) {
      std::printf("state_hash %s  steps %ld  already complete: nothing to do\n",
                  r.state_hash.c_str(), r.steps);
      return;
    }
    std::printf("state_hash %s  steps %ld  wall %.3f s  %.2f ns/particle-step  rebuilds %ld\n",
                r.state_hash.c_str(), r.steps, r.wall_seconds, r.ns_per_particle_step,
                r.neighbour_builds);
  });
}

// CLI11 says "arguments were not expected"; name the nearest option of the subcommand given.
std::string suggest_option(const CLI::App& app, int argc, char** argv) {
  const CLI::App* sub = &app;
  std::vector<std::string> known;
  for (int k = 1; k < argc; ++k)
    for (const CLI::App* c : app.get_subcommands({}))
      if (c->get_name() == argv[k]) sub = c;
  for (const CLI::Option* o : sub->get_options({}))
    for (const std::string& n : o->get_lnames()) known.push_back("--" + n);
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a.rfind("--", 0) != 0) continue;
    const std::string name = a.substr(0, a.find('='));
    if (std::find(known.begin(), known.end(), name) != known.end()) continue;
    std::string best;
    std::size_t best_d = 1000;
    for (const auto& c : known)
      if (std::size_t d = vdwgran::edit_distance(name, c); d < best_d) best_d = d, best = c;
    std::string line = "unknown option " + name + " for '" + sub->get_name() + "'";
    if (best_d <= std::max<std::size_t>(2, name.size() / 3))
      line += " (did you mean " + best + "?)";
    return line;
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  vdwgran::hold_stop_signals();  // until the command takes them (run) or lets them kill (others)
  CLI::App app{
      "vdwgran: granular gas with van der Waals attraction between vibrating walls (Bai & Mazza)"};
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "print the version and the git commit it was built from");
  add_run_command(app);
  vdwgran::add_info_command(app);
  vdwgran::add_analyze_command(app);
  vdwgran::add_export_command(app);
  for (CLI::App* command : app.get_subcommands({}))
    if (command->get_name() != "run")
      command->preparse_callback([](std::size_t) { vdwgran::release_stop_signals(); });
  try {
    app.parse(argc, argv);
    if (version) {
      std::printf("vdwgran %s\n", vdwgran::build_version().c_str());
      return 0;
    }
    if (app.get_subcommands().empty()) {
      std::cout << app.help();
      return 2;
    }
  } catch (const CLI::ExtrasError& e) {
    const std::string hint = suggest_option(app, argc, argv);
    if (hint.empty()) return app.exit(e) == 0 ? 0 : 2;
    std::fprintf(stderr, "vdwgran: error: %s; see vdwgran --help\n", hint.c_str());
    return 2;
  } catch (const CLI::ParseError& e) {
    int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const vdwgran::InputError& e) {
    std::fprintf(stderr, "vdwgran: error: %s\n", e.what());
    return 2;
  } catch (const vdwgran::RunInterrupted& e) {
    std::fprintf(stderr, "vdwgran: %s\n", e.what());
    return 128 + e.signal;  // 130 after SIGINT, 143 after SIGTERM
  } catch (const vdwgran::SimulationError& e) {
    std::fprintf(stderr, "vdwgran: simulation stopped: %s\n", e.what());
    return 3;
  } catch (const std::bad_alloc&) {  // the input needs more memory than the process may use
    std::fprintf(stderr,
                 "vdwgran: error: out of memory (the input needs more than this process may use: "
                 "see ulimit -v, or use a smaller scene or fewer --threads)\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "vdwgran: internal error (a bug, please report it): %s\n", e.what());
    return 1;
  }
  return 0;
}
