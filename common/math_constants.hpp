// Mathematical constants, once for the whole project (lbmcore keeps its own: it depends on nothing here).
#pragma once

namespace runout {

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace runout
