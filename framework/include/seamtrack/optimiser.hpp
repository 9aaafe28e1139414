// Optimiser plugins solve a problem the framework poses: a calibration, a layer plan. A problem is
// a typed, data-only object (inputs and outputs) identified by a type string. Concrete problem
// types live in their own SDK headers and are only added, never changed: a change is a new type.
#pragma once

#include <string>
#include <string_view>

#include "seamtrack/component.hpp"

namespace seamtrack {

class Problem {
 public:
  virtual ~Problem() = default;
  // e.g. "calibration.cone-plate.v1"
  [[nodiscard]] virtual std::string_view type() const = 0;
};

enum class Termination {
  converged,       // met its convergence rule; the result is usable
  no_convergence,  // ran out of iterations or time; the result is the best so far
  failure,         // could not produce a result
};

std::string_view to_string(Termination termination) noexcept;

// What an optimisation did (after Ceres' Solver::Summary).
struct Summary {
  Termination termination = Termination::failure;
  std::string message;
  int iterations = 0;
  double initial_cost = 0;
  double final_cost = 0;
  double seconds = 0;

  [[nodiscard]] bool usable() const { return termination == Termination::converged; }
  // One line: "converged after 12 iterations, cost 3.2e+01 -> 1.1e-02 in 0.84 s".
  [[nodiscard]] std::string brief_report() const;
  // Several lines, one per field, plus the message.
  [[nodiscard]] std::string full_report() const;
};

class Optimiser : public Component {
 public:
  static constexpr Kind kind = Kind::optimiser;

  // Whether this optimiser solves problems of that type. Any state.
  [[nodiscard]] virtual bool accepts(std::string_view problem_type) const = 0;
  // Solves in place: reads the problem's inputs, writes its outputs. States: active.
  virtual Result<Summary> optimise(Problem& problem) = 0;
};

}  // namespace seamtrack
