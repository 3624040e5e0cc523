#include "core/session.h"

namespace spherecal {

std::string AxisName(int axis) { return std::string(1, static_cast<char>('x' + axis)); }

}  // namespace spherecal
