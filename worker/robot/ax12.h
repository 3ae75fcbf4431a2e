#pragma once
// AX-12 position units (docs/reference/bioloid.md §2, thesis table 3.1): 1024 steps over
// 300 degrees, 512 = the joint's zero. Shared by the world, the exporters and the tests so a
// unit means the same everywhere.
#include <algorithm>
#include <cmath>
#include <numbers>

namespace simloid::sim {

inline constexpr int kAx12CenterUnits = 512;
inline constexpr int kAx12MaxUnits = 1023;
inline constexpr double kAx12RadPerUnit = (300.0 / 1024.0) * std::numbers::pi / 180.0;
// Accelerometer full scale: a reading of 1.0 is 11.72 m/s^2 (table 3.1).
inline constexpr double kAccelFullScale = 11.72;

inline int RadToAx12Units(double rad) {
  const long u = std::lround(rad / kAx12RadPerUnit) + kAx12CenterUnits;
  return static_cast<int>(std::clamp<long>(u, 0, kAx12MaxUnits));
}

inline double Ax12UnitsToRad(int units) {
  return (std::clamp(units, 0, kAx12MaxUnits) - kAx12CenterUnits) * kAx12RadPerUnit;
}

}  // namespace simloid::sim
