#include "sim/provenance.hpp"

#include <omp.h>
#include <unistd.h>

#include <ctime>

#include "build_info.hpp"

namespace vdwgran {

std::string build_commit() { return build_info::git_commit; }
bool build_dirty() { return build_info::git_dirty; }
std::string build_compiler() { return build_info::compiler; }
std::string build_flags() { return build_info::flags; }

std::string build_version() {
  std::string c = build_commit();
  return std::string(build_info::version) + " (commit " + c.substr(0, 12) +
         (build_dirty() ? ", dirty" : "") + ")";
}

std::string host_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

int thread_count() { return omp_get_max_threads(); }

std::string utc_now() {
  std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::vector<std::pair<std::string, std::string>> provenance_table() {
  return {{"version", build_version()},
          {"git_commit", build_commit()},
          {"git_dirty", build_dirty() ? "true" : "false"},
          {"compiler", build_compiler()},
          {"flags", build_flags()},
          {"host", host_name()},
          {"threads", std::to_string(thread_count())},
          {"created", utc_now()}};
}

}  // namespace vdwgran
