// `spherecal check SESSION`: validates a session folder and prints a summary (units, radius,
// pose convention, profile axes, samples, groups); exit 2 on bad input, 0 otherwise.
#pragma once

#include <ostream>
#include <string>

#include "core/session_io.h"

namespace spherecal {

int CheckCommand(const std::string& folder, const SessionReadOptions& read, std::ostream& out);

}  // namespace spherecal
