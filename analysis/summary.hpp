// summary.json: the small file the figure scripts read (schema in analysis/README.md).
#pragma once
#include <nlohmann/json.hpp>

#include "analysis/report.hpp"

namespace vdwgran::analysis {

nlohmann::json summary_json(const AnalysisReport& report);

}  // namespace vdwgran::analysis
