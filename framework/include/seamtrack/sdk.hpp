// Everything a plugin author needs, in one include.
#pragma once

#include "seamtrack/abi.h"
#include "seamtrack/capabilities/motion.hpp"
#include "seamtrack/component.hpp"
#include "seamtrack/detector.hpp"
#include "seamtrack/error.hpp"
#include "seamtrack/log.hpp"
#include "seamtrack/optimiser.hpp"
#include "seamtrack/options.hpp"
#include "seamtrack/params.hpp"
#include "seamtrack/plugin.hpp"
#include "seamtrack/pose.hpp"
#include "seamtrack/profile.hpp"
#include "seamtrack/robot_link.hpp"
#include "seamtrack/sensor.hpp"
#include "seamtrack/time.hpp"
#include "seamtrack/version.hpp"
