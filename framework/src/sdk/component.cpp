#include <fmt/format.h>

#include "seamtrack/component.hpp"
#include "seamtrack/optimiser.hpp"

namespace seamtrack {

std::string_view to_string(Kind kind) noexcept {
  switch (kind) {
    case Kind::sensor:
      return "sensor";
    case Kind::robot_link:
      return "robot-link";
    case Kind::detector:
      return "detector";
    case Kind::optimiser:
      return "optimiser";
  }
  return "unknown";
}

std::optional<Kind> kind_from_string(std::string_view text) noexcept {
  for (Kind k : {Kind::sensor, Kind::robot_link, Kind::detector, Kind::optimiser})
    if (to_string(k) == text) return k;
  return std::nullopt;
}

std::string_view to_string(State state) noexcept {
  switch (state) {
    case State::unconfigured:
      return "unconfigured";
    case State::inactive:
      return "inactive";
    case State::active:
      return "active";
    case State::finalized:
      return "finalized";
    case State::error:
      return "error";
  }
  return "unknown";
}

std::string_view to_string(Termination termination) noexcept {
  switch (termination) {
    case Termination::converged:
      return "converged";
    case Termination::no_convergence:
      return "no convergence";
    case Termination::failure:
      return "failure";
  }
  return "unknown";
}

std::string Summary::brief_report() const {
  return fmt::format("{} after {} iterations, cost {:.3g} -> {:.3g} in {:.2f} s",
                     to_string(termination), iterations, initial_cost, final_cost, seconds);
}

std::string Summary::full_report() const {
  return fmt::format(
      "termination   {}\niterations    {}\ninitial cost  {:.6g}\nfinal cost    {:.6g}\n"
      "time          {:.3f} s\nusable        {}\n{}",
      to_string(termination), iterations, initial_cost, final_cost, seconds,
      usable() ? "yes" : "no", message);
}

}  // namespace seamtrack
