// Capability of a robot link: the controller's programs ("jobs" on Yaskawa): select one and start
// it, as a weld program is started from the cell.
#pragma once

#include <string_view>

#include "seamtrack/error.hpp"

namespace seamtrack {

class Jobs {
 public:
  static constexpr std::string_view capability_id = "seamtrack.jobs.v1";
  virtual ~Jobs() = default;

  // Makes `name` the job to run, from `line` (0: its start).
  virtual Status select_job(std::string_view name, int line) = 0;
  // Starts the selected job. The controller refuses without remote mode, play mode, servo power.
  virtual Status start_job() = 0;
};

}  // namespace seamtrack
