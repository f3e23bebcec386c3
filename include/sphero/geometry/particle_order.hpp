#pragma once
// The order particles are kept in memory. The pair loop reads both particles of every listed pair,
// so particles that are neighbours in space should be neighbours in memory: otherwise at large N
// nearly every pair misses the caches. cell_order sorts particles by the cells of the neighbour
// list's grid, row by row (a row runs along the flow, x), and by column within a row.
//
// Rows along the flow keep their locality under shear: the host flow moves a whole row at one
// speed and slides rows past each other, which changes which columns face each other but not
// that a particle's neighbours lie in its own row or the two next to it, i.e. within about
// 2 N / rows of its index. (A Hilbert or Morton order of the cells is finer at the start but is
// torn apart by the shear within a strain of order one.)
//
// A permutation `perm` lists, for each new index k, the old index perm[k] (a gather); `order`
// maps an internal index to the user's particle label.
#include <cstdint>
#include <vector>

#include "sphero/geometry/configuration.hpp"

namespace sphero {

// Row-major cell order of c on the grid the neighbour list uses for this skin (cells of at least
// the interaction range, positions wrapped). Particles of one cell keep their relative order, so
// the result depends only on c. Empty when the grid is smaller than 3 x 3 (the list then tests
// all pairs and the order does not matter).
std::vector<std::int32_t> cell_order(const Configuration& c, double skin);

// v[k] <- v[perm[k]] for every per-particle array (scratch: a buffer of the same length).
void gather(std::vector<double>& v, const std::vector<std::int32_t>& perm,
            std::vector<double>& scratch);
void gather(std::vector<std::int32_t>& v, const std::vector<std::int32_t>& perm);
// Every per-particle array of c (the box stays).
void gather(Configuration& c, const std::vector<std::int32_t>& perm);

// The configuration in the user's labels: particle order[k] of the result is particle k of c.
Configuration in_user_labels(const Configuration& c, const std::vector<std::int32_t>& order);

// The identity order of n particles.
std::vector<std::int32_t> identity_order(std::size_t n);

// Whether `order` holds every label 0..n-1 once.
bool is_permutation(const std::vector<std::int32_t>& order, std::size_t n);

}  // namespace sphero
