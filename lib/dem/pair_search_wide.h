// The neighbour search's AVX-512 form (NeighborList::find_pairs): one particle's candidates in the
// cells about it, 8 at a time, without the scalar walk's branch at the end of every cell.
#pragma once

#include <cstddef>
#include <cstdint>

#include "dem/vec3.h"

namespace clinker::dem::internal {

// The particles cell_particles[first, end) of one or more neighbouring cells (each cell's
// ascending), seen through the periodic shift of image `code`.
struct CellStretch {
  uint32_t first, end;
  uint8_t code;
};

// Particle i's pairs j > i within r_i + r_j + skin among the stretches' particles, in stretch
// order and ascending within a cell: j into j_out, the stretch's image code into image_out;
// returns their number. Each lane makes the scalar walk's test on the same operands
// (d = x_i - (x_j + shift), (d.x d.x + d.y d.y) + d.z d.z < ((r_i + r_j) + skin)^2), so the same
// pairs are found. Both outputs need room for 8 entries past the candidates. Only where
// wide_available() (wide.h) says the CPU has AVX-512.
std::size_t near_pairs_wide(const Vec3* x, const double* radius, const uint32_t* cell_particles,
                            const Vec3* shifts, const CellStretch* stretches,
                            std::size_t n_stretches, uint32_t i, double skin, uint32_t* j_out,
                            uint8_t* image_out);

}  // namespace clinker::dem::internal
