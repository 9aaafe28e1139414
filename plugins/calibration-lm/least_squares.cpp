#include "least_squares.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <ceres/autodiff_cost_function.h>
#include <ceres/crs_matrix.h>
#include <ceres/evaluation_callback.h>
#include <ceres/jet.h>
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

// The measurement chain of reference_deviation (model.hpp, eqs. 1-11) split in two: the part that
// depends on the parameters only (trigonometry; camera to sensor to flange, one affine map; the
// user frame), set once per evaluation point, and the part per observation. The deviations and
// their derivatives agree with the model's templates to rounding (tested).
template <typename T>
struct ChainAt {
  std::array<T, model::kParamCount> p;
  T cos_theta, sin_theta, tan_alpha;
  model::Mat3<T> camera_to_flange, user_rotation;
  model::Vec3<T> camera_to_flange_offset, user_translation;

  void set(const std::array<T, model::kParamCount>& values) {
    using std::cos;
    using std::sin;
    using std::tan;
    p = values;
    const T theta = model::radians(p[model::theta_deg]);
    cos_theta = cos(theta);
    sin_theta = sin(theta);
    tan_alpha = tan(model::radians(p[model::alpha_deg]));
    // flange = R_he (R_s^T (camera - o_s)) + t_he
    const T* he = p.data() + model::kHandEyeOffset;
    camera_to_flange = model::rotation_zyx_deg(he[3], he[4], he[5]) *
                       model::sensor_axes_in_camera(p.data()).transpose();
    camera_to_flange_offset = model::Vec3<T>(he[0], he[1], he[2]) -
                              camera_to_flange * model::sensor_origin_in_camera(p.data());
    const T* user = p.data() + model::kUserFrameOffset;
    user_rotation = model::rotation_zyx_deg(user[3], user[4], user[5]);
    user_translation = {user[0], user[1], user[2]};
  }
  // Where the observation's ray meets the laser plane, in the camera frame.
  [[nodiscard]] model::Vec3<T> camera(const ReferenceObservation& o) const {
    const model::Vec2<T> n = model::normalised(p.data(), T(o.u_px), T(o.v_px));
    const T z = p[model::l_mm] / (cos_theta * n.y() - sin_theta * n.x() + tan_alpha);
    return {n.y() * z, -n.x() * z, z};
  }
  [[nodiscard]] model::Vec3<T> deviation(const ReferenceObservation& o,
                                         const model::Vec3<T>& camera) const {
    const model::Vec3<T> flange = camera_to_flange * camera + camera_to_flange_offset;
    // The robot's pose is data: its entries multiply the Jets as doubles (the model's cast to
    // T adds zero derivatives, to the same result).
    const Eigen::Matrix3d& r = o.flange_in_base.linear();
    const Eigen::Vector3d t = o.flange_in_base.translation();
    model::Vec3<T> base;
    for (int k = 0; k < 3; ++k)
      base[k] = r(k, 0) * flange[0] + r(k, 1) * flange[1] + r(k, 2) * flange[2] + t[k];
    return user_rotation.transpose() * (base - user_translation) - o.reference_mm.cast<T>();
  }
};

using Jet = ceres::Jet<double, model::kParamCount>;

}  // namespace

// Ceres calls PrepareForEvaluation with the point written into the block before it evaluates any
// residual there (also for Problem::Evaluate).
class SharedChain : public ceres::EvaluationCallback {
 public:
  SharedChain(const double* block, const Units& units) : block_(block), units_(units) {}
  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override {
    if (!new_evaluation_point && (jets_ready_ || !evaluate_jacobians)) return;
    std::array<double, model::kParamCount> values;
    for (std::size_t i = 0; i < model::kParamCount; ++i) values[i] = block_[i] * units_[i];
    std::copy(block_, block_ + model::kParamCount, at_.begin());
    doubles_.set(values);
    prepared_ = true;
    jets_ready_ = evaluate_jacobians;
    if (!evaluate_jacobians) return;
    // Seeded as AutoDiffCostFunction seeds the block: derivative i with respect to block[i].
    std::array<Jet, model::kParamCount> jets;
    for (std::size_t i = 0; i < model::kParamCount; ++i)
      jets[i] = Jet(block_[i], static_cast<int>(i)) * units_[i];
    jets_.set(jets);
  }
  // The chain set for `block`, or null when it was set for another point (then the residual
  // computes the whole chain itself).
  [[nodiscard]] const ChainAt<double>* at(const double* block) const {
    return prepared_ && std::equal(at_.begin(), at_.end(), block) ? &doubles_ : nullptr;
  }
  [[nodiscard]] const ChainAt<Jet>* at(const Jet* block) const {
    if (!jets_ready_) return nullptr;
    for (std::size_t i = 0; i < model::kParamCount; ++i)
      if (block[i].a != at_[i]) return nullptr;
    return &jets_;
  }

 private:
  const double* block_;
  Units units_;
  std::array<double, model::kParamCount> at_{};
  bool prepared_ = false, jets_ready_ = false;
  ChainAt<double> doubles_;
  ChainAt<Jet> jets_;
};

namespace {

// One observation's deviation (reference_deviation) as a function of the parameter block.
class DeviationResidual {
 public:
  DeviationResidual(const ReferenceObservation& observation, const Units& units,
                    const SharedChain& shared)
      : observation_(observation), units_(units), shared_(shared) {}

  template <typename T>
  bool operator()(const T* block, T* residual) const {
    const model::Vec3<T> deviation = evaluate(block);
    if (!deviation.allFinite()) return false;
    for (int k = 0; k < 3; ++k) residual[k] = deviation[k];
    return true;
  }

 private:
  // A ray that meets the laser plane behind the camera (or never) gives no point: NaN, the step
  // is refused and Ceres tries a shorter one.
  template <typename T>
  model::Vec3<T> evaluate(const T* block) const {
    if (const ChainAt<T>* chain = shared_.at(block)) {
      const model::Vec3<T> camera = chain->camera(observation_);
      if (!(value_of(camera.z()) > 0 && std::isfinite(value_of(camera.z()))))
        return model::Vec3<T>::Constant(T(std::nan("")));
      return chain->deviation(observation_, camera);
    }
    std::array<T, model::kParamCount> p;
    model::Parameters values;
    for (std::size_t i = 0; i < model::kParamCount; ++i) {
      p[i] = block[i] * units_[i];
      values[i] = value_of(p[i]);
    }
    const double z = model::camera_point(values.data(), observation_.u_px, observation_.v_px).z();
    if (!(z > 0 && std::isfinite(z))) return model::Vec3<T>::Constant(T(std::nan("")));
    return reference_deviation(p.data(), observation_);
  }

  ReferenceObservation observation_;
  Units units_;
  const SharedChain& shared_;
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
    : units_(units),
      shared_(std::make_unique<SharedChain>(block_.data(), units_)),
      problem_([this] {
        ceres::Problem::Options options;
        options.evaluation_callback = shared_.get();
        return options;
      }()) {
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
            new DeviationResidual(problem.observations[i], units_, *shared_)),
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

LeastSquares::~LeastSquares() = default;

bool LeastSquares::shares_chain_at_block(bool jets) const {
  if (!shared_->at(block_.data())) return false;
  if (!jets) return true;
  std::array<Jet, model::kParamCount> seeded;
  for (std::size_t i = 0; i < model::kParamCount; ++i)
    seeded[i] = Jet(block_[i], static_cast<int>(i));
  return shared_->at(seeded.data()) != nullptr;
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
