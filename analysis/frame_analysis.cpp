#include "analysis/frame_analysis.hpp"

#include <algorithm>

#include "analysis/density.hpp"
#include "analysis/neighbors.hpp"

namespace vdwgran::analysis {

namespace {

template <class T>
std::vector<double> select(const std::vector<T>& values, const std::vector<std::uint8_t>& mask) {
  std::vector<double> out;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (mask[i]) out.push_back(static_cast<double>(values[i]));
  }
  return out;
}

double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / v.size();
}

std::vector<double> z_histogram(const std::vector<double>& z, int z_max) {
  return histogram(z, z_max + 1, -0.5, z_max + 0.5);
}

// Bonds within r_c (sorted by (i, j)) and the neighbour count within the local-density
// radius, from one cell-list pass.
void short_range_pairs(const Box& box, const Positions& positions, double rc, double r_local,
                       std::vector<Pair>& bonds, std::vector<int>& local_count) {
  const double rc2 = rc * rc, rl2 = r_local * r_local;
  local_count.assign(positions.size(), 0);
  bonds.clear();
  CellList cells(box, positions, std::max(rc, r_local));
  cells.for_each_pair([&](std::int32_t i, std::int32_t j, Vec3 d, double r2) {
    if (r2 < rl2) {
      ++local_count[i];
      ++local_count[j];
    }
    if (r2 < rc2) bonds.push_back(Pair{i, j, d, std::sqrt(r2)});
  });
  std::sort(bonds.begin(), bonds.end(),
            [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
}

}  // namespace

FrameAnalysis analyze_frame(const Box& box, const Positions& positions,
                            const AnalysisOptions& options, RdfHistogram* rdf) {
  const std::size_t n = positions.size();
  const PhaseThresholds& t = options.phase;
  FrameAnalysis out;

  std::vector<Pair> bonds;
  std::vector<int> local_count;
  short_range_pairs(box, positions, options.rc_d, t.local_radius_d, bonds, local_count);

  out.z = coordination(n, bonds);
  const BondOrder q6 = bond_order(n, bonds, 6);
  out.q6 = q6.q;
  out.q4 = bond_order(n, bonds, 4).q;
  const SolidBonds solid = solid_bonds(q6, bonds, t.solid_bond_threshold, t.min_solid_bonds);
  out.solid_bonds = solid.count;
  out.crystalline = solid.crystalline;

  out.local_phi = local_filling_fraction(box, positions, local_count, t.local_radius_d);
  out.dense.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.dense[i] = out.local_phi[i] >= t.dense_local_phi;

  const std::vector<std::uint8_t> everyone(n, 1);
  const Clusters contact = find_clusters(box, n, bonds, everyone);
  const Clusters solid_clusters = find_clusters(box, n, bonds, solid.crystalline, solid.is_solid);
  out.cluster_label = contact.label;
  out.solid_cluster_label = solid_clusters.label;
  const Clusters dense_clusters = find_clusters(box, n, bonds, out.dense);
  out.dense_cluster_label = dense_clusters.label;

  // Histograms, all particles and the dense part.
  FrameHistograms& h = out.histograms;
  const std::vector<double> z_all(out.z.begin(), out.z.end());
  const std::vector<double> q6_dense = select(out.q6, out.dense);
  h.q6 = histogram(out.q6, options.q_bins, 0.0, 1.0);
  h.q6_dense = histogram(q6_dense, options.q_bins, 0.0, 1.0);
  h.q4 = histogram(out.q4, options.q_bins, 0.0, 1.0);
  h.q4_dense = histogram(select(out.q4, out.dense), options.q_bins, 0.0, 1.0);
  h.z = z_histogram(z_all, options.z_max);
  const std::vector<double> z_dense = select(out.z, out.dense);
  h.z_dense = z_histogram(z_dense, options.z_max);
  h.x_profile = x_profile(box, positions, x_profile_bins(box, t.profile_bin_d));

  FrameMetrics& m = out.metrics;
  for (std::size_t i = 0; i < n; ++i) {
    m.n_dense += out.dense[i];
    m.n_crystalline += out.crystalline[i];
  }
  int dense_crystalline = 0;
  for (std::size_t i = 0; i < n; ++i) dense_crystalline += out.dense[i] && out.crystalline[i];
  const double nn = n > 0 ? double(n) : 1.0;
  m.dense_fraction = m.n_dense / nn;
  m.crystalline_fraction = m.n_crystalline / nn;
  m.dense_crystalline_fraction = m.n_dense > 0 ? double(dense_crystalline) / m.n_dense : 0.0;
  m.mean_z = mean(z_all);
  m.mean_z_dense = mean(z_dense);
  m.mean_q6 = mean(out.q6);
  m.mean_q6_dense = mean(q6_dense);
  m.mean_local_phi = mean(out.local_phi);
  m.largest_cluster = contact.largest();
  m.largest_solid_cluster = solid_clusters.largest();
  m.largest_dense_cluster = dense_clusters.largest();

  PhaseEvidence& e = out.evidence;
  e.largest_cluster_fraction = contact.largest() / nn;
  e.largest_cluster_spans_x = !contact.spans.empty() && contact.spans[0][0];
  e.profile_max = *std::max_element(h.x_profile.begin(), h.x_profile.end());
  e.profile_min = *std::min_element(h.x_profile.begin(), h.x_profile.end());
  e.dense_crystalline_fraction = m.dense_crystalline_fraction;
  e.mean_local_phi = m.mean_local_phi;
  out.phase = classify_phase(e, t);

  if (rdf != nullptr) {
    CellList far(box, positions, rdf->r_max());
    far.for_each_pair(
        [&](std::int32_t, std::int32_t, Vec3, double r2) { rdf->add_pair(std::sqrt(r2)); });
    rdf->add_frame();
  }
  return out;
}

}  // namespace vdwgran::analysis
