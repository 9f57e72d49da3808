// Reading H5MD files, the outputs of run_analyze, and bad input as InputError.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>

#include "analysis/analyze.hpp"
#include "analysis/fit.hpp"
#include "analysis/frame_metrics.hpp"
#include "analysis/h5md_io.hpp"
#include "h5/h5.hpp"
#include "sim/error.hpp"
#include "support.hpp"

namespace vdwgran::analysis {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  // Per process, so that two builds running their tests at once do not share files.
  const fs::path dir = fs::temp_directory_path() /
                       ("vdwgran_analysis_test_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

test::H5mdFile two_phase_file(const fs::path& path, int frames = 3) {
  test::H5mdFile f;
  f.path = path.string();
  f.box.length = {40.0, 7.0 * std::sqrt(2.0), 10.0};
  f.box.periodic = {true, true, false};
  std::mt19937_64 rng(9);
  Positions base;
  const double a = std::sqrt(2.0);
  const Vec3 basis[4] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 7; ++j)
      for (int i = 0; i < 8; ++i)
        for (const Vec3& b : basis)
          base.push_back(Vec3{0.2, 0.0, 0.8} + a * Vec3{i + b.x, j + b.y, k + b.z});
  for (int t = 0; t < frames; ++t) {
    Positions p = base;
    const Positions gas = test::random_sequential(rng, f.box, 150, 1.3, 15.0, 37.0, 0.5, 9.5, p);
    p.insert(p.end(), gas.begin(), gas.end());
    f.frames.push_back(p);
  }
  return f;
}

std::string error_of(const AnalyzeRequest& q) {
  try {
    run_analyze(q);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

TEST(H5mdReader, ReadsHeaderBoxAndFrames) {
  const fs::path dir = scratch("reader");
  test::H5mdFile f = two_phase_file(dir / "traj.h5");
  f.time_dependent_box = true;
  test::write_h5md(f);
  H5mdReader r(f.path);
  const TrajectoryHeader& h = r.header();
  EXPECT_EQ(h.n_frames, 3u);
  EXPECT_EQ(h.n_particles, f.frames[0].size());
  EXPECT_EQ(h.steps, (std::vector<std::int64_t>{0, 1000, 2000}));
  EXPECT_TRUE(h.box_time_dependent);
  EXPECT_EQ(h.boundary, (std::array<std::string, 3>{"periodic", "periodic", "none"}));
  EXPECT_EQ(h.periodic, (std::array<bool, 3>{true, true, false}));
  ASSERT_TRUE(h.diameter_m.has_value());
  EXPECT_DOUBLE_EQ(*h.diameter_m, 70e-6);
  EXPECT_EQ(h.scene_hash.value_or(""), "abc123");
  EXPECT_DOUBLE_EQ(h.derived.at("amplitude_d"), 0.5);
  EXPECT_NEAR(r.edges(2)[0], 40.0 * 70e-6, 1e-15);
  const std::vector<double> p = r.positions(1);
  EXPECT_NEAR(p[3], f.frames[1][1].x * 70e-6, 1e-15);
}

TEST(RunAnalyze, WritesSummaryAndAnalysisNextToTheRun) {
  const fs::path dir = scratch("run");
  test::write_h5md(two_phase_file(dir / "traj.h5", 4));
  AnalyzeRequest q;
  q.input = dir.string();
  q.frames = "0:-1";
  const AnalyzeResult result = run_analyze(q);
  EXPECT_EQ(result.analysis_path, (dir / "analysis.h5").string());
  EXPECT_TRUE(fs::exists(dir / "analysis.h5"));
  EXPECT_FALSE(fs::exists(dir / "analysis.h5.part"));
  EXPECT_FALSE(fs::exists(dir / "summary.json.part"));
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["schema"], 1);
  EXPECT_EQ(j["phase"], "PC-gas");
  EXPECT_EQ(j["frames"]["count"], 4);
  EXPECT_EQ(j["frames"]["first"], 0);
  EXPECT_EQ(j["frames"]["last"], 3);
  EXPECT_EQ(j["scene_hash"], "abc123");
  EXPECT_EQ(j["N"], 1494);
  EXPECT_EQ(j["rdf"]["normalisation"], "slab");
  EXPECT_GE(j["rdf"]["r_d"].back().get<double>(), 4.0);
  EXPECT_EQ(j["histograms"]["q6"].size(), 100u);
  EXPECT_EQ(j["histograms"]["q_edges"].size(), 101u);
  EXPECT_EQ(j["histograms"]["z"].size(), 17u);
  for (const char* key :
       {"dense_local_phi", "plug_fraction", "density_contrast", "cluster_fraction",
        "pc_crystalline_fraction", "liquid_local_phi", "solid_bond_threshold", "min_solid_bonds",
        "rc_d", "solid_rc_d", "nucleus_size", "local_radius_d", "profile_bin_d"}) {
    EXPECT_TRUE(j["thresholds"].contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(j["thresholds"]["solid_rc_d"].get<double>(), 1.35);
  // One entry per analysed frame in every time series, the plot scripts' keys included.
  for (const char* key :
       {"crystalline_fraction", "dense_crystalline_fraction", "largest_solid_cluster_fraction",
        "plug_crystalline_fraction", "fcc_fraction", "hcp_fraction", "bcc_fraction", "ico_fraction",
        "largest_solid_cluster"}) {
    ASSERT_TRUE(j["time_series"].contains(key)) << key;
    EXPECT_EQ(j["time_series"][key].size(), 4u) << key;
  }
  // The FCC plug (1344 of 1494) is FCC to a-CNA in its interior and one solid cluster, so
  // the nucleus of 100 is there from the first frame.
  EXPECT_GT(j["time_series"]["fcc_fraction"][0].get<double>(), 0.3);
  EXPECT_GT(j["time_series"]["largest_solid_cluster"][0].get<int>(), 1000);
  EXPECT_EQ(j["nucleation"]["size"], 100);
  EXPECT_EQ(j["nucleation"]["frame"], 0);
  EXPECT_DOUBLE_EQ(j["nucleation"]["time"].get<double>(), 0.0);
  // The plug is the same crystal in every frame: no growth, over all 4 frames.
  EXPECT_EQ(j["nucleation"]["growth_frames"], 4);
  EXPECT_LT(std::abs(j["nucleation"]["growth_rate_per_s"].get<double>()), 1e-9);
  for (const char* key : {"fcc", "hcp", "bcc", "ico", "other"}) {
    EXPECT_TRUE(j["structure"].contains(key)) << key;
  }
  // The FCC plug's q6 is the highest peak of the dense part.
  bool fcc_peak = false;
  for (double q : j["q6_peaks"]) fcc_peak |= std::abs(q - 0.5745) < 0.01;
  EXPECT_TRUE(fcc_peak) << j["q6_peaks"].dump();
  EXPECT_NEAR(j["mean_Z_dense"].get<double>(), 10.0, 2.0);
  // The crystalline particles are the plug's interior and its faces: Z within r_c = 1.01 d
  // is 12 inside (the largest bin) and 8-9 on a face, never a gas particle's 0.
  const std::vector<double> zc = j["histograms"]["z_crystalline"];
  ASSERT_EQ(zc.size(), 17u);
  EXPECT_EQ(std::max_element(zc.begin(), zc.end()) - zc.begin(), 12);
  EXPECT_EQ(zc[0], 0.0);
  EXPECT_GT(j["mean_Z_crystalline"].get<double>(), j["mean_Z_dense"].get<double>());
  EXPECT_GT(j["mean_Z_crystalline"].get<double>(), 10.5);
  EXPECT_EQ(j["time_series"]["mean_Z_crystalline"].size(), 4u);
  EXPECT_LT(fs::file_size(dir / "summary.json"), 100000u);
  // Default frames: the second half. A stride ends on the last frame it reaches.
  q.frames = "";
  EXPECT_EQ(run_analyze(q).report.first, 2u);
  q.frames = "0:3";
  q.stride = 2;
  const AnalysisReport strided = run_analyze(q).report;
  EXPECT_EQ(strided.frames.size(), 2u);
  EXPECT_EQ(strided.last, 2u);
  // Same input, same options: the same summary, byte for byte.
  q.stride = 1;
  q.summary = (dir / "again.json").string();
  run_analyze(q);
  q.summary = (dir / "again2.json").string();
  run_analyze(q);
  std::ifstream a(dir / "again.json"), b(dir / "again2.json");
  const std::string sa((std::istreambuf_iterator<char>(a)), {}),
      sb((std::istreambuf_iterator<char>(b)), {});
  EXPECT_EQ(sa, sb);
}

// Four frames of a uniform random gas, then two of the FCC plug in its gas: the run's result
// is the late state's only when the averages take the late frames (--average).
TEST(RunAnalyze, AveragesTakeTheWindowTheSeriesTakeEveryFrame) {
  const fs::path dir = scratch("average");
  test::H5mdFile f = two_phase_file(dir / "traj.h5", 2);
  std::mt19937_64 rng(4);
  const std::size_t n = f.frames[0].size();
  for (int t = 0; t < 4; ++t) {
    f.frames.insert(f.frames.begin(),
                    test::uniform_points(rng, n, 0.0, f.box.length[0], f.box.length[1], 0.5, 9.5));
  }
  test::write_h5md(f);
  AnalyzeRequest q;
  q.input = dir.string();
  q.frames = "0:";
  const AnalysisReport all = run_analyze(q).report;
  EXPECT_NE(all.phase, "PC-gas");
  EXPECT_EQ(all.average_count, 6u);
  q.average = "-2:";
  q.summary = (dir / "late.json").string();
  const AnalysisReport late = run_analyze(q).report;
  EXPECT_EQ(late.phase, "PC-gas");
  EXPECT_EQ(late.phase_counts, (std::map<std::string, int>{{"PC-gas", 2}}));
  EXPECT_EQ(late.frames.size(), 6u);  // the series and the nucleation time: every frame
  EXPECT_EQ(late.nucleation_frame.value_or(99), 4u);
  // Two frames from the nucleus on: too few for a growth rate.
  EXPECT_FALSE(late.growth_rate_per_s.has_value());
  EXPECT_EQ(late.growth_frames, 2u);
  // The averages are those of an analysis of the window alone, bit for bit.
  q.frames = "4:5";
  q.average = "";
  q.summary = (dir / "window.json").string();
  const AnalysisReport window = run_analyze(q).report;
  EXPECT_EQ(late.q6_dense, window.q6_dense);
  EXPECT_EQ(late.z, window.z);
  EXPECT_EQ(late.rdf.g, window.rdf.g);
  EXPECT_EQ(late.x_profile, window.x_profile);
  EXPECT_EQ(late.mean, window.mean);
  EXPECT_NE(late.q6_dense, all.q6_dense);
  std::ifstream in(dir / "late.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["frames"]["average"]["first"], 4);
  EXPECT_EQ(j["frames"]["average"]["last"], 5);
  EXPECT_EQ(j["frames"]["average"]["count"], 2);
  EXPECT_EQ(j["time_series"]["phase"].size(), 6u);
  // A window outside the analysed frames, or holding none of a stride's, is refused.
  q.frames = "2:";
  q.average = "0:3";
  EXPECT_NE(error_of(q).find("--average '0:3' selects frames 0..3, outside the analysed frames "
                             "2..5"),
            std::string::npos)
      << error_of(q);
  q.frames = "0:";
  q.stride = 4;
  q.average = "1:3";
  EXPECT_NE(error_of(q).find("hold no analysed frame"), std::string::npos) << error_of(q);
  q.stride = 1;
  q.average = "x";
  EXPECT_NE(error_of(q).find("--average 'x'"), std::string::npos) << error_of(q);
}

// A crystal that grows: of the 1344 FCC sites, 336, 672, 1008 and all 1344 hold their particle
// in frames 0-3 (1 ms apart), the others are scattered as a random gas. The growth rate is the
// least-squares slope of the crystalline fraction from the nucleus on, positive here.
// Each row of frame_metrics() drives its outputs: /frames/NAME of analysis.h5 holds its value
// on every analysed frame, summary.json its time series (when it has one) and its frame
// average (when it has one) at its JSON pointer, and the rows are all the time series there is.
TEST(RunAnalyze, EachFrameMetricIsWrittenWhereItsRowSays) {
  const fs::path dir = scratch("metrics");
  test::H5mdFile f = two_phase_file(dir / "traj.h5", 2);
  std::mt19937_64 rng(5);
  f.frames.insert(f.frames.begin(),
                  test::uniform_points(rng, f.frames[0].size(), 0.0, f.box.length[0],
                                       f.box.length[1], 0.5, 9.5));
  test::write_h5md(f);
  AnalyzeRequest q;
  q.input = dir.string();
  q.frames = "0:";
  q.average = "1:";  // the crystal's two frames, not the gas before them
  const AnalysisReport r = run_analyze(q).report;
  ASSERT_EQ(r.frames.size(), 3u);
  std::ifstream in(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  const h5::Handle file = h5::open_file((dir / "analysis.h5").string(), h5::Mode::read);
  std::set<std::string> names, series = {"step", "time", "phase"};
  for (const FrameMetric& m : frame_metrics()) {
    EXPECT_TRUE(names.insert(m.name).second) << m.name << " twice";
    std::vector<double> values;
    for (const FrameRecord& fr : r.frames) values.push_back(m.of(fr));
    EXPECT_EQ(h5::read_dataset<double>(file, std::string("frames/") + m.name), values) << m.name;
    if (m.series) {
      EXPECT_TRUE(series.insert(m.series).second) << m.series << " twice";
      EXPECT_EQ(j["time_series"][m.series].get<std::vector<double>>(), values) << m.name;
      if (m.kind == kCount) EXPECT_TRUE(j["time_series"][m.series][0].is_number_integer());
    }
    if (m.mean) {
      const double mean = 0.0 + values[1] / 2 + values[2] / 2;  // in frame order
      EXPECT_EQ(r.mean.at(m.name), mean) << m.name;
      EXPECT_EQ(j.at(nlohmann::json::json_pointer(m.mean)).get<double>(), mean) << m.name;
      if (m.average_attribute)
        EXPECT_EQ(h5::read_attribute<double>(h5::open_group(file, "average"), m.name).value_or(-1),
                  mean);
    } else {
      EXPECT_EQ(r.mean.count(m.name), 0u) << m.name;
    }
  }
  std::set<std::string> keys;
  for (const auto& [key, value] : j["time_series"].items()) keys.insert(key);
  EXPECT_EQ(keys, series);
}

TEST(RunAnalyze, GrowthRateIsTheSlopeOfTheCrystallineFraction) {
  const fs::path dir = scratch("growth");
  test::H5mdFile f = two_phase_file(dir / "traj.h5", 1);
  const Positions full = f.frames[0];
  f.frames.clear();
  std::mt19937_64 rng(5);
  for (int quarter = 1; quarter <= 4; ++quarter) {
    const std::size_t kept = 336 * quarter;
    Positions p(full.begin(), full.begin() + kept);
    const Positions gas =
        test::uniform_points(rng, full.size() - kept, 15.0, 37.0, f.box.length[1], 0.5, 9.5);
    p.insert(p.end(), gas.begin(), gas.end());
    f.frames.push_back(p);
  }
  test::write_h5md(f);
  AnalyzeRequest q;
  q.input = dir.string();
  q.frames = "0:";
  const AnalysisReport r = run_analyze(q).report;
  ASSERT_EQ(r.nucleation_frame.value_or(99), 0u);
  EXPECT_EQ(r.growth_frames, 4u);
  std::vector<double> t, x;
  for (const FrameRecord& fr : r.frames) {
    t.push_back(*fr.time);
    x.push_back(fr.metrics.crystalline_fraction);
  }
  EXPECT_LT(x[0], x[1]);
  EXPECT_LT(x[2], x[3]);
  ASSERT_TRUE(r.growth_rate_per_s.has_value());
  EXPECT_DOUBLE_EQ(*r.growth_rate_per_s, line_slope(t, x).value());
  // About 336 sites of N per ms: the faces, a larger share of the smaller blocks, make the
  // crystalline fraction grow a little faster than the sites.
  EXPECT_GT(*r.growth_rate_per_s, 0.8 * 336.0 / full.size() / 1e-3);
  EXPECT_LT(*r.growth_rate_per_s, 1.2 * 336.0 / full.size() / 1e-3);
}

TEST(RunAnalyze, OutputDirectoryAndFile) {
  const fs::path dir = scratch("out");
  test::write_h5md(two_phase_file(dir / "traj.h5", 1));
  AnalyzeRequest q;
  q.input = (dir / "traj.h5").string();
  q.output = (dir / "elsewhere").string();
  run_analyze(q);
  EXPECT_TRUE(fs::exists(dir / "elsewhere" / "analysis.h5"));
  EXPECT_TRUE(fs::exists(dir / "elsewhere" / "summary.json"));
  q.output = (dir / "named.h5").string();
  run_analyze(q);
  EXPECT_TRUE(fs::exists(dir / "named.h5"));
}

TEST(FrameRange, ParsesInclusiveAndNegativeIndices) {
  EXPECT_EQ(parse_frame_range("", 10).first, 5u);
  EXPECT_EQ(parse_frame_range("", 1).first, 0u);
  EXPECT_EQ(parse_frame_range("2:4", 10).last, 4u);
  EXPECT_EQ(parse_frame_range("-3:", 10).first, 7u);
  EXPECT_EQ(parse_frame_range(":-2", 10).last, 8u);
  EXPECT_EQ(parse_frame_range("7", 10).last, 7u);
  EXPECT_THROW(parse_frame_range("5:2", 10), InputError);
  EXPECT_THROW(parse_frame_range("0:10", 10), InputError);
  EXPECT_THROW(parse_frame_range("a:b", 10), InputError);
}

TEST(BadInput, NotHdf5NotH5mdMissingDatasetNoFramesNoDiameter) {
  const fs::path dir = scratch("bad");
  AnalyzeRequest q;

  std::ofstream(dir / "text.h5") << "not an hdf5 file\n";
  q.input = (dir / "text.h5").string();
  EXPECT_NE(error_of(q).find("is not an HDF5 file"), std::string::npos) << error_of(q);

  test::H5mdFile f = two_phase_file(dir / "no_h5md.h5", 1);
  f.write_h5md_group = false;
  test::write_h5md(f);
  q.input = f.path;
  EXPECT_NE(error_of(q).find("no /h5md group"), std::string::npos) << error_of(q);

  f = two_phase_file(dir / "no_value.h5", 1);
  f.write_position_value = false;
  test::write_h5md(f);
  q.input = f.path;
  EXPECT_NE(error_of(q).find("/particles/all/position/value"), std::string::npos) << error_of(q);

  f = two_phase_file(dir / "empty.h5", 1);
  f.frames[0].clear();
  test::write_h5md(f);
  q.input = f.path;
  EXPECT_NE(error_of(q).find("no particles"), std::string::npos) << error_of(q);

  f = two_phase_file(dir / "zero_frames.h5", 0);
  test::write_h5md(f);
  q.input = f.path;
  EXPECT_NE(error_of(q).find("no frames"), std::string::npos) << error_of(q);

  f = two_phase_file(dir / "no_diameter.h5", 1);
  f.write_diameter = false;
  test::write_h5md(f);
  q.input = f.path;
  EXPECT_NE(error_of(q).find("--diameter"), std::string::npos) << error_of(q);
  q.diameter = 70e-6;
  EXPECT_EQ(error_of(q), "(no InputError)");
  EXPECT_EQ(run_analyze(q).report.diameter_source, "command line");

  q.input = (dir / "missing").string();
  EXPECT_NE(error_of(q).find("no such file"), std::string::npos) << error_of(q);
  q.input = dir.string();
  EXPECT_NE(error_of(q).find("traj.h5"), std::string::npos) << error_of(q);

  q.input = (dir / "no_diameter.h5").string();
  q.options.rc_d = -1.0;
  EXPECT_NE(error_of(q).find("--rc"), std::string::npos) << error_of(q);
}

// A trajectory written by /usr/bin/python3 + h5py (variable-length strings, float32
// positions, time-dependent box, no /parameters), when CTest provides it.
TEST(ForeignFile, H5pyTrajectory) {
  const char* path = std::getenv("VDWGRAN_H5PY_TRAJ");
  if (path == nullptr) GTEST_SKIP() << "VDWGRAN_H5PY_TRAJ not set (run through CTest)";
  AnalyzeRequest q;
  q.input = path;
  q.output = (scratch("h5py") / "analysis.h5").string();
  EXPECT_NE(error_of(q).find("--diameter"), std::string::npos);
  q.diameter = 70e-6;
  q.frames = ":";
  const AnalyzeResult r = run_analyze(q);
  EXPECT_EQ(r.report.phase, "PC-gas");
  EXPECT_EQ(r.report.creator, "h5py-writer 1.0");
  EXPECT_TRUE(r.report.boundary[2] == "none");
  EXPECT_EQ(r.report.frames.size(), 2u);
}

}  // namespace
}  // namespace vdwgran::analysis
