#include "least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <ceres/crs_matrix.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/normal_prior.h>

namespace seamtrack::lm {
namespace {

double value_of(double x) {
  return x;
}
template <int N>
double value_of(const ceres::Jet<double, N>& x) {
  return x.a;
}

// One observation's deviation (reference_deviation) as a function of the parameter block.
class DeviationResidual {
 public:
  DeviationResidual(const ReferenceObservation& observation, const Units& units)
      : observation_(observation), units_(units) {}

  template <typename T>
  bool operator()(const T* block, T* residual) const {
    std::array<T, model::kParamCount> p;
    model::Parameters values;
    for (std::size_t i = 0; i < model::kParamCount; ++i) {
      p[i] = block[i] * units_[i];
      values[i] = value_of(p[i]);
    }
    // A ray that meets the laser plane behind the camera (or never) gives no point: the step is
    // refused and Ceres tries a shorter one.
    const double z = model::camera_point(values.data(), observation_.u_px, observation_.v_px).z();
    if (!(z > 0 && std::isfinite(z))) return false;
    const model::Vec3<T> deviation = reference_deviation(p.data(), observation_);
    for (int k = 0; k < 3; ++k) residual[k] = deviation[k];
    return true;
  }

 private:
  ReferenceObservation observation_;
  Units units_;
};

ceres::LossFunction* make_loss(const Weighting& weighting) {
  switch (weighting.loss) {
    case Loss::huber:
      return new ceres::HuberLoss(weighting.loss_scale_mm);
    case Loss::cauchy:
      return new ceres::CauchyLoss(weighting.loss_scale_mm);
    case Loss::none:
      return nullptr;
  }
  return nullptr;
}

}  // namespace

LeastSquares::LeastSquares(const ConeCalibrationProblem& problem,
                           const std::vector<Rejection>& rejected, const model::Parameters& at,
                           const Units& units, const Weighting& weighting)
    : units_(units) {
  std::vector<int> fixed;
  for (std::size_t i = 0; i < model::kParamCount; ++i) {
    block_[i] = at[i] / units_[i];
    if (problem.fixed[i])
      fixed.push_back(static_cast<int>(i));
    else
      free_.push_back(i);
  }
  problem_.AddParameterBlock(
      block_.data(), model::kParamCount,
      fixed.empty() ? nullptr : new ceres::SubsetManifold(model::kParamCount, fixed));

  // One loss object serves every block; the problem deletes it once.
  ceres::LossFunction* loss = make_loss(weighting);
  for (std::size_t i = 0; i < problem.observations.size(); ++i) {
    if (!rejected.empty() && rejected[i] != Rejection::none) continue;
    problem_.AddResidualBlock(
        new ceres::AutoDiffCostFunction<DeviationResidual, 3, model::kParamCount>(
            new DeviationResidual(problem.observations[i], units_)),
        loss, block_.data());
    ++used_;
  }
  if (used_ == 0) delete loss;

  // Priors on the free parameters only: a fixed one cannot move away from its start.
  std::vector<std::size_t> priors;
  for (std::size_t i : free_)
    if (problem.prior_sigma[i] > 0) priors.push_back(i);
  if (!priors.empty()) {
    ceres::Matrix a = ceres::Matrix::Zero(static_cast<int>(priors.size()), model::kParamCount);
    ceres::Vector b(model::kParamCount);
    for (std::size_t i = 0; i < model::kParamCount; ++i) b[i] = problem.start[i] / units_[i];
    for (std::size_t k = 0; k < priors.size(); ++k) {
      const std::size_t i = priors[k];
      a(static_cast<int>(k), static_cast<int>(i)) =
          weighting.noise_mm * units_[i] / problem.prior_sigma[i];
    }
    problem_.AddResidualBlock(new ceres::NormalPrior(a, b), nullptr, block_.data());
  }
}

model::Parameters LeastSquares::parameters() const {
  model::Parameters p;
  for (std::size_t i = 0; i < model::kParamCount; ++i) p[i] = block_[i] * units_[i];
  return p;
}

Eigen::MatrixXd LeastSquares::jacobian(bool apply_loss, int threads) {
  ceres::Problem::EvaluateOptions options;
  options.parameter_blocks = {block_.data()};
  options.apply_loss_function = apply_loss;
  options.num_threads = threads;
  ceres::CRSMatrix crs;
  if (!problem_.Evaluate(options, nullptr, nullptr, nullptr, &crs)) return {};
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) dense(r, crs.cols[k]) = crs.values[k];
  return dense;
}

Units jacobi_units(const ConeCalibrationProblem& problem, const std::vector<Rejection>& rejected,
                   const model::Parameters& at) {
  Units units;
  units.fill(1.0);
  const auto in_use =
      static_cast<std::size_t>(std::count(rejected.begin(), rejected.end(), Rejection::none));
  const std::size_t every = in_use >= 800 ? 8 : 1;  // small problems: every row
  std::vector<Rejection> sample = rejected;
  for (std::size_t i = 0, used = 0; i < sample.size(); ++i)
    if (sample[i] == Rejection::none && used++ % every != 0) sample[i] = Rejection::outlier;
  LeastSquares raw(problem, sample, at, units, Weighting{.loss = Loss::none});
  const Eigen::MatrixXd j = raw.jacobian(false);
  if (j.cols() != static_cast<Eigen::Index>(raw.free().size())) return units;
  for (std::size_t k = 0; k < raw.free().size(); ++k) {
    const double norm = j.col(static_cast<Eigen::Index>(k)).norm();
    if (norm > 0 && std::isfinite(norm)) units[raw.free()[k]] = 1 / norm;
  }
  return units;
}

}  // namespace seamtrack::lm
