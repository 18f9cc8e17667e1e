#pragma once
/// \file math/chain_dimensions.hpp
/// The one check of a chain's dimensions that both models make at construction.
///
///     check_chain_dimensions(n, link_length);   // throws std::invalid_argument naming the argument
#include <cmath>
#include <stdexcept>
#include <string>

#include "snakecpp/math/types.hpp"

namespace snakecpp {

/// Throws std::invalid_argument unless 4 <= n <= kMaxWheels (fewer than 4 wheels leave no redundancy to switch
/// over) and link_length is finite and > 0.
template <typename Scalar>
void check_chain_dimensions(int n, const Scalar& link_length) {
  if (n < 4 || n > kMaxWheels)
    throw std::invalid_argument("n = " + std::to_string(n) + " is out of range: need 4 <= n <= " +
                                std::to_string(kMaxWheels));
  using std::isfinite;
  if (!(link_length > Scalar(0)) || !isfinite(link_length))
    throw std::invalid_argument("link_length must be finite and > 0");
}

}  // namespace snakecpp
