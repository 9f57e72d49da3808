#include "analysis/fit.hpp"

#include <Eigen/Dense>
#include <stdexcept>

namespace vdwgran::analysis {

std::optional<double> line_slope(const std::vector<double>& x, const std::vector<double>& y) {
  if (x.size() != y.size()) throw std::invalid_argument("line_slope: x and y differ in length");
  const Eigen::Index n = static_cast<Eigen::Index>(x.size());
  if (n < 3) return std::nullopt;
  Eigen::MatrixXd design(n, 2);
  design.col(0).setOnes();
  design.col(1) = Eigen::Map<const Eigen::VectorXd>(x.data(), n);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
  if (qr.rank() < 2) return std::nullopt;
  const Eigen::Vector2d coefficients = qr.solve(Eigen::Map<const Eigen::VectorXd>(y.data(), n));
  return coefficients(1);
}

}  // namespace vdwgran::analysis
