// Random vectors drawn in one order on every compiler.
//
// DrawVector2(d, rng) = (x, y), each coordinate an independent draw of d,
// y drawn first. Written as Eigen::Vector2d(d(rng), d(rng)), the order of
// the two draws would be the compiler's (C++ leaves a call's arguments
// unsequenced; GCC and clang evaluate them in opposite orders), and so
// would every simulated image error. y first is the order GCC's builds
// drew them in, so that results measured before this existed still hold.
#pragma once

#include <Eigen/Core>

namespace dltsync {

template <typename Distribution, typename Engine>
Eigen::Vector2d DrawVector2(Distribution& distribution, Engine& engine) {
  const double y = distribution(engine);
  const double x = distribution(engine);
  return {x, y};
}

}  // namespace dltsync
