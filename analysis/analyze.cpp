#include "analysis/analyze.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "analysis/fit.hpp"
#include "analysis/frame_metrics.hpp"
#include "analysis/h5md_io.hpp"
#include "analysis/summary.hpp"
#include "sim/error.hpp"

namespace vdwgran::analysis {

namespace fs = std::filesystem;

namespace {

constexpr double kPi = 3.14159265358979323846;

long long parse_index(const std::string& text, const std::string& spec, const std::string& option) {
  std::size_t used = 0;
  long long v = 0;
  try {
    v = std::stoll(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() || text.empty()) {
    throw InputError(option + " '" + spec + "': '" + text +
                     "' is not an integer (allowed: FIRST:LAST, inclusive frame indices, "
                     "negative from the end)");
  }
  return v;
}

void require(bool ok, const std::string& option, double value, const std::string& allowed) {
  if (!ok) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "%g", value);
    throw InputError(option + " = " + buffer + " is not allowed (" + allowed + ")");
  }
}

// The most bins a histogram over space may have (g(r), the x profile): more is a typo in an
// option, and the memory would grow without bound.
constexpr double kMaxBins = 1e6;

// Positions farther than this many box lengths from the box are damaged data (wrapping them
// would keep no significant digit); unwrapped trajectories stay far inside.
constexpr double kMaxBoxLengthsAway = 1000.0;

std::string number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", v);
  return buffer;
}

// A box less than a particle across holds no particle: a unit or --diameter mistake.
void check_box(const Box& box, const std::string& path, std::size_t frame, double diameter) {
  for (int k = 0; k < 3; ++k) {
    if (!(box.length[k] > 1.0) || !std::isfinite(box.length[k])) {
      throw InputError(path + ": frame " + std::to_string(frame) + ": box edge " +
                       std::string(1, "xyz"[k]) + " is " + number(box.length[k]) + " d (" +
                       number(box.length[k] * diameter) + " / diameter " + number(diameter) +
                       "); allowed: more than one particle diameter and finite (check --diameter "
                       "and the units of the file)");
    }
  }
}

void check_position(const Vec3& p, const Box& box, const std::string& path, std::size_t frame,
                    std::size_t i) {
  for (int k = 0; k < 3; ++k) {
    const double away = std::max(-p[k], p[k] - box.length[k]) / box.length[k];
    if (!std::isfinite(p[k]) || away > kMaxBoxLengthsAway) {
      throw InputError(path + ": frame " + std::to_string(frame) + " particle " +
                       std::to_string(i) + " has " + std::string(1, "xyz"[k]) + " = " +
                       number(p[k]) + " d, box edge " + number(box.length[k]) +
                       " d (allowed: finite, within " + number(kMaxBoxLengthsAway) +
                       " box lengths of the box)");
    }
  }
}

// Two particles at the same point: damaged data (and a neighbour search without end when many
// pile up, as unwritten frames read as zeros do).
void check_distinct(const Positions& positions, const std::string& path, std::size_t frame) {
  std::vector<std::size_t> order(positions.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::size_t i) {
    return std::tuple(positions[i].x, positions[i].y, positions[i].z);
  };
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < order.size(); ++k) {
    if (key(order[k]) == key(order[k - 1])) {
      const std::size_t a = std::min(order[k], order[k - 1]), b = std::max(order[k], order[k - 1]);
      throw InputError(path + ": frame " + std::to_string(frame) + ": particles " +
                       std::to_string(a) + " and " + std::to_string(b) +
                       " are at the same position (" + number(positions[a].x) + ", " +
                       number(positions[a].y) + ", " + number(positions[a].z) +
                       " d); a trajectory's particles are distinct");
    }
  }
}

// The analysed frames that the averages take: r.frames[begin, end).
struct Averaged {
  const FrameRecord* first;
  const FrameRecord* past_last;
  const FrameRecord* begin() const { return first; }
  const FrameRecord* end() const { return past_last; }
  std::size_t size() const { return static_cast<std::size_t>(past_last - first); }
};

std::vector<double> sum_rows(Averaged frames, std::vector<double> FrameHistograms::*member) {
  std::vector<double> total;
  for (const FrameRecord& f : frames) {
    const std::vector<double>& row = f.histograms.*member;
    if (total.empty()) total.assign(row.size(), 0.0);
    if (row.size() != total.size()) continue;
    for (std::size_t k = 0; k < row.size(); ++k) total[k] += row[k];
  }
  return total;
}

// The profile rolled so that the centre of its excess density (circular mean over the
// periodic x direction) sits in the middle bin: a plug that drifts along x averages sharp.
std::vector<double> centred(const std::vector<double>& p) {
  const int n = static_cast<int>(p.size());
  double mean = 0.0;
  for (double v : p) mean += v / n;
  double c = 0.0, s = 0.0;
  for (int k = 0; k < n; ++k) {
    const double excess = std::max(0.0, p[k] - mean);
    c += excess * std::cos(2.0 * kPi * (k + 0.5) / n);
    s += excess * std::sin(2.0 * kPi * (k + 0.5) / n);
  }
  if (c == 0.0 && s == 0.0) return p;
  double centre = std::atan2(s, c) / (2.0 * kPi) * n - 0.5;  // in bins
  if (centre < 0.0) centre += n;
  const int shift = static_cast<int>(std::lround(n / 2 - centre));
  std::vector<double> out(n);
  for (int k = 0; k < n; ++k) out[((k + shift) % n + n) % n] = p[k];
  return out;
}

std::string reason() { return std::strerror(errno); }

// Writes text to path (a temporary name of the caller's), with the reason when it fails.
void write_text(const std::string& path, const std::string& text) {
  std::FILE* out = std::fopen(path.c_str(), "wb");
  if (out == nullptr) throw OutputError("cannot write " + path + ": " + reason());
  const bool written = std::fwrite(text.data(), 1, text.size(), out) == text.size();
  const std::string why = written ? "" : reason();
  const bool flushed = std::fflush(out) == 0 && fsync(fileno(out)) == 0;
  const std::string why_flush = flushed ? "" : reason();
  std::fclose(out);
  if (!written || !flushed) {
    std::remove(path.c_str());
    throw OutputError("cannot write " + path + ": " + (written ? why_flush : why));
  }
}

// A summary.json written by `vdwgran analyze` (its "creator"), which a new one may replace.
bool is_summary_file(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec) || fs::file_size(path, ec) > (std::uintmax_t(1) << 30))
    return false;
  std::ifstream in(path, std::ios::binary);
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  return j.is_object() && j.value("creator", std::string()) == "vdwgran analyze";
}

bool same_file(const fs::path& a, const fs::path& b) {
  std::error_code ec;
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

// Refuses outputs that would replace the input, each other, or any file that is not an
// earlier output of `vdwgran analyze` (a trajectory, a checkpoint, a scene...).
void check_outputs(const fs::path& input, const fs::path& analysis, const fs::path& summary,
                   const AnalyzeRequest& q) {
  const std::string a = "-o " + (q.output.empty() ? analysis.string() : q.output);
  const std::string s = "--summary " + (q.summary.empty() ? summary.string() : q.summary);
  if (same_file(analysis, input))
    throw InputError(a + " would overwrite the input " + input.string());
  if (same_file(summary, input))
    throw InputError(s + " would overwrite the input " + input.string());
  if (same_file(analysis, summary))
    throw InputError(s + " is the analysis file " + analysis.string() +
                     " too (allowed: two different files)");
  std::error_code ec;
  if (fs::exists(analysis, ec) && !is_analysis_file(analysis.string()))
    throw InputError(a + ": " + analysis.string() +
                     " exists and is not an analysis.h5 written by vdwgran analyze; refusing to "
                     "replace it (name another file or directory)");
  if (fs::exists(summary, ec) && !is_summary_file(summary))
    throw InputError(s + ": " + summary.string() +
                     " exists and is not a summary.json written by vdwgran analyze; refusing to "
                     "replace it (name another file)");
}

}  // namespace

FrameRange parse_frame_range(const std::string& spec, std::size_t n_frames,
                             const std::string& option) {
  const long long n = static_cast<long long>(n_frames);
  if (n == 0) throw InputError("the trajectory has no frames");
  if (spec.empty()) return FrameRange{n_frames / 2, n_frames - 1};
  const std::size_t colon = spec.find(':');
  std::string a = spec, b = spec;
  if (colon != std::string::npos) {
    a = spec.substr(0, colon);
    b = spec.substr(colon + 1);
  }
  long long first = a.empty() ? 0 : parse_index(a, spec, option);
  long long last = b.empty() ? n - 1 : parse_index(b, spec, option);
  if (first < 0) first += n;
  if (last < 0) last += n;
  if (first < 0 || first >= n || last < 0 || last >= n || first > last) {
    throw InputError(option + " '" + spec + "' selects no frames of the " + std::to_string(n) +
                     " in the trajectory (allowed: FIRST:LAST with 0 <= FIRST <= LAST < " +
                     std::to_string(n) + ", negative from the end)");
  }
  return FrameRange{static_cast<std::size_t>(first), static_cast<std::size_t>(last)};
}

FrameRange parse_average_range(const std::string& spec, std::size_t n_frames, FrameRange analysed) {
  if (spec.empty()) return analysed;
  const FrameRange w = parse_frame_range(spec, n_frames, "--average");
  if (w.first < analysed.first || w.last > analysed.last) {
    throw InputError("--average '" + spec + "' selects frames " + std::to_string(w.first) + ".." +
                     std::to_string(w.last) + ", outside the analysed frames " +
                     std::to_string(analysed.first) + ".." + std::to_string(analysed.last) +
                     " (allowed: a window of --frames)");
  }
  return w;
}

void validate(const AnalysisOptions& o) {
  const PhaseThresholds& t = o.phase;
  require(o.rc_d > 0.0 && o.rc_d < 5.0, "--rc", o.rc_d, "0 < rc < 5, in units of d");
  require(o.solid_rc_d > 0.0 && o.solid_rc_d < 5.0, "--solid-rc", o.solid_rc_d,
          "0 < solid rc < 5, in units of d");
  require(o.nucleus_size >= 1, "--nucleus-size", o.nucleus_size, ">= 1 particle");
  require(t.local_radius_d >= 1.0 && t.local_radius_d < 5.0, "--local-radius", t.local_radius_d,
          "1 <= radius < 5, in units of d");
  require(o.rdf_r_max_d >= 0.0, "--rdf-rmax", o.rdf_r_max_d, ">= 0 d; 0 skips g(r)");
  require(o.rdf_dr_d > 0.0 && o.rdf_dr_d <= 1.0, "--rdf-dr", o.rdf_dr_d, "0 < dr <= 1 d");
  require(t.density_contrast >= 1.0, "--density-contrast", t.density_contrast, ">= 1");
  require(t.profile_bin_d > 0.0, "--profile-bin", t.profile_bin_d, "> 0 d");
  for (auto [name, v] : {std::pair{"--dense-phi", t.dense_local_phi},
                         {"--plug-fraction", t.plug_fraction},

                         {"--liquid-phi", t.liquid_local_phi},
                         {"--cluster-fraction", t.cluster_fraction},
                         {"--pc-fraction", t.pc_crystalline_fraction}}) {
    require(v >= 0.0 && v <= 1.0, name, v, "0..1");
  }
  require(t.solid_bond_threshold > -1.0 && t.solid_bond_threshold < 1.0, "--solid-bond",
          t.solid_bond_threshold, "-1 < threshold < 1");
  require(t.min_solid_bonds >= 1, "--min-solid-bonds", t.min_solid_bonds, ">= 1");
  require(o.q_bins >= 2 && o.q_bins <= 10000, "--q-bins", o.q_bins, "2..10000");
}

AnalysisReport analyze_trajectory(const H5mdReader& reader, const AnalysisOptions& options,
                                  FrameRange range, FrameRange average, std::size_t stride,
                                  double diameter, const std::string& diameter_source) {
  validate(options);
  const TrajectoryHeader& hd = reader.header();
  if (!(diameter > 0.0) || !std::isfinite(diameter)) {
    throw InputError(hd.path + ": the particle diameter must be > 0, got " +
                     std::to_string(diameter));
  }
  if (stride == 0) throw InputError("--stride must be >= 1, got 0");
  const int walled = !hd.periodic[0] + !hd.periodic[1] + !hd.periodic[2];
  if (walled > 1) {
    throw InputError(hd.path + ": /particles/" + hd.group + "/box boundary is [" + hd.boundary[0] +
                     ", " + hd.boundary[1] + ", " + hd.boundary[2] +
                     "]; the analysis (slab g(r), local phi) allows at most one \"none\" "
                     "(walled) direction");
  }

  AnalysisReport r;
  r.input_path = hd.path;
  r.scene_hash = hd.scene_hash;
  r.creator = hd.creator;
  r.diameter_m = diameter;
  r.diameter_source = diameter_source;
  r.n_particles = hd.n_particles;
  r.n_frames_in_file = hd.n_frames;
  r.boundary = hd.boundary;
  r.derived = hd.derived;
  r.options = options;
  r.first = range.first;
  r.last = range.last;
  r.stride = stride;

  std::optional<RdfHistogram> rdf;
  std::vector<double> seconds;
  Positions positions(hd.n_particles);
  for (std::size_t frame = range.first; frame <= range.last; frame += stride) {
    const std::array<double, 3> edges = reader.edges(frame);
    Box box;
    for (int k = 0; k < 3; ++k) {
      box.length[k] = edges[k] / diameter;
      box.periodic[k] = hd.periodic[k];
    }
    check_box(box, hd.path, frame, diameter);
    const std::vector<double> raw = reader.positions(frame);
    for (std::size_t i = 0; i < hd.n_particles; ++i) {
      const Vec3 p{raw[3 * i] / diameter, raw[3 * i + 1] / diameter, raw[3 * i + 2] / diameter};
      check_position(p, box, hd.path, frame, i);
      positions[i] = box.wrap(p);
    }
    check_distinct(positions, hd.path, frame);
    require(box.length[0] / options.phase.profile_bin_d <= kMaxBins, "--profile-bin",
            options.phase.profile_bin_d,
            "at most " + number(kMaxBins) + " bins across the box, Lx = " + number(box.length[0]) +
                " d");
    if (!rdf && options.rdf_r_max_d > 0.0) {
      r.rdf_r_max_used =
          std::min(options.rdf_r_max_d, rdf_r_max_limit(box, options.rdf_normalisation));
      require(
          r.rdf_r_max_used / options.rdf_dr_d <= kMaxBins, "--rdf-dr", options.rdf_dr_d,
          "at most " + number(kMaxBins) + " bins up to r_max = " + number(r.rdf_r_max_used) + " d");
      rdf.emplace(r.rdf_r_max_used, options.rdf_dr_d);
      r.rdf_r_max_used = rdf->r_max();
    }
    for (int k = 0; k < 3; ++k) {
      const double reach =
          std::max({options.rc_d, options.solid_rc_d, options.phase.local_radius_d});
      if (box.periodic[k] && !(reach < 0.5 * box.length[k])) {
        throw InputError(hd.path + ": box edge " + std::to_string(k) + " is only " +
                         std::to_string(box.length[k]) +
                         " d; the neighbour radii need more than twice --rc, --solid-rc and "
                         "--local-radius");
      }
    }

    const bool averaged = frame >= average.first && frame <= average.last;
    const auto start = std::chrono::steady_clock::now();
    FrameAnalysis a = analyze_frame(box, positions, options, rdf && averaged ? &*rdf : nullptr);
    const double dt =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    seconds.push_back(dt);

    FrameRecord rec;
    rec.index = frame;
    rec.step = hd.steps[frame];
    if (!hd.times.empty()) rec.time = hd.times[frame];
    rec.metrics = a.metrics;
    rec.evidence = a.evidence;
    rec.phase = a.phase;
    rec.histograms = a.histograms;
    rec.seconds = dt;
    r.frames.push_back(std::move(rec));
    r.box = box;
    r.last_frame = std::move(a);
    if (frame + stride < frame) break;  // overflow guard
  }

  r.last = r.frames.back().index;  // the last frame analysed (stride may stop short of LAST)

  // Averages over the analysed frames in the window.
  const FrameRecord* all = r.frames.data();
  Averaged avg{all, all};
  while (avg.first != all + r.frames.size() && avg.first->index < average.first) ++avg.first;
  avg.past_last = avg.first;
  while (avg.past_last != all + r.frames.size() && avg.past_last->index <= average.last) {
    ++avg.past_last;
  }
  if (avg.size() == 0) {
    throw InputError("--average: frames " + std::to_string(average.first) + ".." +
                     std::to_string(average.last) + " hold no analysed frame (--stride " +
                     std::to_string(stride) + " from frame " + std::to_string(range.first) +
                     "); allowed: a window that holds at least one");
  }
  r.average_first = avg.first->index;
  r.average_last = (avg.past_last - 1)->index;
  r.average_count = avg.size();
  const double qw = 1.0 / options.q_bins;
  r.q6 = to_density(sum_rows(avg, &FrameHistograms::q6), qw);
  r.q6_dense = to_density(sum_rows(avg, &FrameHistograms::q6_dense), qw);
  r.q4 = to_density(sum_rows(avg, &FrameHistograms::q4), qw);
  r.q4_dense = to_density(sum_rows(avg, &FrameHistograms::q4_dense), qw);
  r.z = to_density(sum_rows(avg, &FrameHistograms::z), 1.0);
  r.z_dense = to_density(sum_rows(avg, &FrameHistograms::z_dense), 1.0);
  r.z_crystalline = to_density(sum_rows(avg, &FrameHistograms::z_crystalline), 1.0);
  const std::size_t nx = avg.first->histograms.x_profile.size();
  r.x_profile.assign(nx, 0.0);
  r.x_profile_centred.assign(nx, 0.0);
  int profiles = 0;
  for (const FrameRecord& f : avg) {
    if (f.histograms.x_profile.size() != nx) continue;
    const std::vector<double> c = centred(f.histograms.x_profile);
    for (std::size_t k = 0; k < nx; ++k) {
      r.x_profile[k] += f.histograms.x_profile[k];
      r.x_profile_centred[k] += c[k];
    }
    ++profiles;
  }
  for (std::size_t k = 0; k < nx; ++k) {
    r.x_profile[k] /= profiles;
    r.x_profile_centred[k] /= profiles;
    r.x_bin_centres_d.push_back((k + 0.5) * r.box.length[0] / nx);
  }
  if (rdf) r.rdf = normalise_rdf(*rdf, r.box, hd.n_particles, options.rdf_normalisation);
  r.q6_peaks_dense = find_peaks(r.q6_dense, 0.0, 1.0, options.peaks);
  r.q6_peaks_all = find_peaks(r.q6, 0.0, 1.0, options.peaks);

  // Phase: the most frequent label of the averaged frames; a tie goes to the label seen last.
  std::map<std::string, std::size_t> latest;
  for (const FrameRecord& f : avg) {
    ++r.phase_counts[f.phase.label];
    latest[f.phase.label] = f.index;
  }
  long long best = -1;
  for (const auto& [label, count] : r.phase_counts) {
    const long long c = static_cast<long long>(count);
    if (c > best || (c == best && latest[label] > latest[r.phase])) {
      best = c;
      r.phase = label;
    }
  }

  // The frame averages (frame_metrics.hpp): value / count summed in frame order.
  const double nf = static_cast<double>(avg.size());
  for (const FrameMetric& metric : frame_metrics()) {
    if (!metric.mean) continue;
    double& mean = r.mean[metric.name];
    for (const FrameRecord& f : avg) mean += metric.of(f) / nf;
  }
  for (const FrameRecord& f : r.frames) {
    if (f.metrics.largest_solid_cluster >= options.nucleus_size) {
      r.nucleation_frame = f.index;
      r.nucleation_step = f.step;
      r.nucleation_time = f.time;
      break;
    }
  }
  if (r.nucleation_frame) {
    std::vector<double> times, fractions;
    for (const FrameRecord& f : r.frames) {
      if (f.index < *r.nucleation_frame || !f.time) continue;
      times.push_back(*f.time);
      fractions.push_back(f.metrics.crystalline_fraction);
    }
    r.growth_frames = times.size();
    r.growth_rate_per_s = line_slope(times, fractions);
  }
  std::vector<double> sorted = seconds;
  std::sort(sorted.begin(), sorted.end());
  r.median_frame_seconds = sorted[sorted.size() / 2];
  return r;
}

AnalyzeResult run_analyze(const AnalyzeRequest& q) {
  fs::path input(q.input);
  if (q.input.empty()) throw InputError("analyze: no input given (TRAJ.h5 or RUNDIR)");
  if (fs::is_directory(input)) {
    input /= "traj.h5";
    if (!fs::exists(input)) {
      throw InputError(q.input +
                       ": directory has no traj.h5 (expected a run directory or an "
                       "H5MD file)");
    }
  } else if (!fs::exists(input)) {
    throw InputError(q.input + ": no such file or directory");
  }

  AnalyzeResult out;
  fs::path analysis_path;
  if (q.output.empty()) {
    analysis_path = input.parent_path() / "analysis.h5";
  } else if (fs::path(q.output).extension() == ".h5") {
    analysis_path = q.output;
  } else {
    std::error_code ec;
    fs::create_directories(q.output, ec);
    if (ec) throw OutputError("-o " + q.output + ": cannot create the directory: " + ec.message());
    analysis_path = fs::path(q.output) / "analysis.h5";
  }
  if (analysis_path.has_parent_path() && !fs::is_directory(analysis_path.parent_path())) {
    throw InputError("-o " + q.output + ": directory " + analysis_path.parent_path().string() +
                     " does not exist");
  }
  const fs::path summary_path =
      q.summary.empty() ? analysis_path.parent_path() / "summary.json" : fs::path(q.summary);
  check_outputs(input, analysis_path, summary_path, q);

  H5mdReader reader(input.string(), q.group);
  const TrajectoryHeader& hd = reader.header();
  double diameter = 0.0;
  std::string source;
  if (q.diameter) {
    diameter = *q.diameter;
    source = "command line";
  } else if (hd.diameter_m) {
    diameter = *hd.diameter_m;
    source = "file";
  } else {
    throw InputError(input.string() +
                     ": no /parameters/derived attribute diameter; pass --diameter D (the "
                     "particle diameter in the units of the stored positions, m for vdwgran)");
  }
  if (!(diameter > 0.0) || !std::isfinite(diameter)) {
    throw InputError((source == "file" ? input.string() + ": /parameters/derived/diameter"
                                       : std::string("--diameter")) +
                     " = " + std::to_string(diameter) + " is not allowed (must be > 0)");
  }
  const FrameRange range = parse_frame_range(q.frames, hd.n_frames);
  const FrameRange average = parse_average_range(q.average, hd.n_frames, range);
  out.report = analyze_trajectory(reader, q.options, range, average, q.stride, diameter, source);

  // Both files are complete under temporary names before either is renamed: a failure leaves
  // the old pair (or none), never a new analysis beside an old summary.
  const std::string part = analysis_path.string() + ".part";
  const std::string summary_part = summary_path.string() + ".part";
  try {
    write_analysis_h5(part, out.report);
    write_text(summary_part, summary_json(out.report).dump(1) + "\n");
  } catch (...) {
    std::remove(part.c_str());
    std::remove(summary_part.c_str());
    throw;
  }
  std::error_code ec;
  fs::rename(part, analysis_path, ec);
  if (!ec) fs::rename(summary_part, summary_path, ec);
  if (ec) {
    std::remove(part.c_str());
    std::remove(summary_part.c_str());
    throw OutputError("cannot rename " + part + " or " + summary_part +
                      " into place: " + ec.message());
  }
  out.analysis_path = analysis_path.string();
  out.summary_path = summary_path.string();
  return out;
}

}  // namespace vdwgran::analysis
