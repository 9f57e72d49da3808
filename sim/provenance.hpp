// Where a result came from: the build (commit, dirty flag, compiler, flags) and the host.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace vdwgran {

std::string build_version();  // "0.1.0 (commit abcdef0, dirty)"
std::string build_commit();   // full hash or "unknown"
bool build_dirty();
std::string build_compiler();
std::string build_flags();
std::string host_name();
int thread_count();     // OpenMP threads in use
std::string utc_now();  // ISO 8601

// All of the above as name/value pairs, for /parameters/provenance and the event log.
std::vector<std::pair<std::string, std::string>> provenance_table();

}  // namespace vdwgran
