#pragma once
// The byte-identity reference of the trajectory chunk encoder (see the .cpp).

#include <cstddef>
#include <cstdint>
#include <span>

namespace quadsim::io::reference {

/// deflate_planes() of plane_deflate.hpp as it was; `out` must hold
/// deflate_planes_bound() bytes.
std::size_t deflate_planes(std::span<const std::uint8_t> data, std::size_t plane_size,
                           std::span<std::uint8_t> out);

}  // namespace quadsim::io::reference
