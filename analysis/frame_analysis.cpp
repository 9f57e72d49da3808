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

// What one cell-list pass finds: bonds within r_c and pairs within the solid-bond shell
// (both sorted by (i, j)), and the neighbour count within the local-density radius.
struct ShortRangePairs {
  std::vector<Pair> bonds, solid_pairs;
  std::vector<int> local_count;
};

ShortRangePairs short_range_pairs(const Box& box, const Positions& positions,
                                  const AnalysisOptions& o) {
  const double rc2 = o.rc_d * o.rc_d, rs2 = o.solid_rc_d * o.solid_rc_d;
  const double rl2 = o.phase.local_radius_d * o.phase.local_radius_d;
  ShortRangePairs out{{}, {}, std::vector<int>(positions.size(), 0)};
  // With r_c inside the solid-bond shell (the defaults) the bonds are the nearer solid pairs,
  // taken from the sorted list instead of sorted again.
  const bool nested = o.rc_d <= o.solid_rc_d;
  out.solid_pairs.reserve(8 * positions.size());
  const double reach = std::max({o.rc_d, o.solid_rc_d, o.phase.local_radius_d});
  CellList cells(box, positions, reach);
  cells.for_each_pair([&](std::int32_t i, std::int32_t j, Vec3 d, double r2) {
    if (r2 < rl2) {
      ++out.local_count[i];
      ++out.local_count[j];
    }
    if (r2 < rs2) out.solid_pairs.push_back(Pair{i, j, d, std::sqrt(r2)});
    if (!nested && r2 < rc2) out.bonds.push_back(Pair{i, j, d, std::sqrt(r2)});
  });
  auto by_index = [](const Pair& a, const Pair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; };
  std::sort(out.solid_pairs.begin(), out.solid_pairs.end(), by_index);
  if (nested) {
    for (const Pair& p : out.solid_pairs) {
      if (dot(p.separation, p.separation) < rc2) out.bonds.push_back(p);
    }
  } else {
    std::sort(out.bonds.begin(), out.bonds.end(), by_index);
  }
  return out;
}

}  // namespace

FrameAnalysis analyze_frame(const Box& box, const Positions& positions,
                            const AnalysisOptions& options, RdfHistogram* rdf) {
  const std::size_t n = positions.size();
  const PhaseThresholds& t = options.phase;
  FrameAnalysis out;

  const ShortRangePairs pairs = short_range_pairs(box, positions, options);
  const std::vector<Pair>& bonds = pairs.bonds;

  out.z = coordination(n, bonds);
  out.q6 = bond_order(n, bonds, 6).q;
  out.q4 = bond_order(n, bonds, 4).q;
  // Solid bonds from the q6m vectors over the wider shell (ten Wolde-Frenkel use the first
  // minimum of g(r)); Z, q6 and q4 above keep the paper's r_c.
  const BondOrder q6_solid = bond_order(n, pairs.solid_pairs, 6);
  const SolidBonds solid =
      solid_bonds(q6_solid, pairs.solid_pairs, t.solid_bond_threshold, t.min_solid_bonds);
  out.solid_bonds = solid.count;
  out.crystalline = solid.crystalline;
  out.structure = adaptive_cna(NeighbourLists(n, pairs.solid_pairs));

  out.local_phi = local_filling_fraction(box, positions, pairs.local_count, t.local_radius_d);
  out.dense.resize(n);
  for (std::size_t i = 0; i < n; ++i) out.dense[i] = out.local_phi[i] >= t.dense_local_phi;

  const std::vector<std::uint8_t> everyone(n, 1);
  const Clusters contact = find_clusters(box, n, bonds, everyone);
  const Clusters solid_clusters =
      find_clusters(box, n, pairs.solid_pairs, solid.crystalline, solid.is_solid);
  out.cluster_label = contact.label;
  out.solid_cluster_label = solid_clusters.label;
  // Dense particles joined within the solid-bond shell: a loose plug (spacing up to ~1.3 d)
  // stays one cluster, where bonds within r_c would break it at the first gap.
  const Clusters dense_clusters = find_clusters(box, n, pairs.solid_pairs, out.dense);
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
  // Z within r_c of the crystalline particles: the paper's "Z near 12" of the PC plug.
  const std::vector<double> z_crystalline = select(out.z, out.crystalline);
  h.z_crystalline = z_histogram(z_crystalline, options.z_max);
  h.x_profile = x_profile(box, positions, x_profile_bins(box, t.profile_bin_d));

  FrameMetrics& m = out.metrics;
  int dense_crystalline = 0, plug_crystalline = 0;
  double plug_phi_sum = 0.0, rest_phi_sum = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    m.n_dense += out.dense[i];
    m.n_crystalline += out.crystalline[i];
    dense_crystalline += out.dense[i] && out.crystalline[i];
    const bool in_plug = out.dense_cluster_label[i] == 0;
    plug_crystalline += in_plug && out.crystalline[i];
    (in_plug ? plug_phi_sum : rest_phi_sum) += out.local_phi[i];
  }
  const double nn = n > 0 ? double(n) : 1.0;
  const int plug_size = dense_clusters.largest();
  m.dense_fraction = m.n_dense / nn;
  m.crystalline_fraction = m.n_crystalline / nn;
  m.dense_crystalline_fraction = m.n_dense > 0 ? double(dense_crystalline) / m.n_dense : 0.0;
  m.plug_crystalline_fraction = plug_size > 0 ? double(plug_crystalline) / plug_size : 0.0;
  m.largest_solid_cluster_fraction = solid_clusters.largest() / nn;
  m.structure_fractions = structure_fractions(out.structure);
  m.mean_z = mean(z_all);
  m.mean_z_dense = mean(z_dense);
  m.mean_z_crystalline = mean(z_crystalline);
  m.mean_q6 = mean(out.q6);
  m.mean_q6_dense = mean(q6_dense);
  m.mean_local_phi = mean(out.local_phi);
  m.largest_cluster = contact.largest();
  m.largest_solid_cluster = solid_clusters.largest();
  m.largest_dense_cluster = plug_size;

  PhaseEvidence& e = out.evidence;
  e.largest_cluster_fraction = contact.largest() / nn;
  e.largest_cluster_spans_x = !contact.spans.empty() && contact.spans[0][0];
  e.plug_fraction = plug_size / nn;
  e.plug_spans_x = !dense_clusters.spans.empty() && dense_clusters.spans[0][0];
  // No particle outside the plug reads 0: a plug that does not wrap around x leaves an
  // empty region, the thinnest gas.
  const std::size_t outside = n - static_cast<std::size_t>(plug_size);
  e.plug_local_phi = plug_size > 0 ? plug_phi_sum / plug_size : 0.0;
  e.rest_local_phi = outside > 0 ? rest_phi_sum / outside : 0.0;
  e.plug_crystalline_fraction = m.plug_crystalline_fraction;
  e.mean_local_phi = m.mean_local_phi;
  e.profile_max = *std::max_element(h.x_profile.begin(), h.x_profile.end());
  e.profile_min = *std::min_element(h.x_profile.begin(), h.x_profile.end());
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
