// Case similarity from opponent influence grids (§3.3.6, Eq. 3.1-3.2, Fig. 3.11).
//
// Each opponent spreads an influence over the grid cells around its own: at grid
// (Chebyshev) distance d <= 2 the weight is 1 / f(d) with f(d) = 0.5 - 0.75 d + 2.25 d^2,
// i.e. 2 in its cell, 0.5 in the ring around it and 0.125 in the next (Fig. 3.11); the
// weights of one player sum to kPlayerPenalty = 8. Influences of several opponents add.
//
// The difference of a case from a situation is the summed absolute difference of the two
// grids divided by the situation's opponent count, plus kPlayerPenalty for every opponent
// the two differ by in number; a case is similar when that difference is at most
// kPlayerPenalty times the case's opponent count.
#ifndef MURAL_AGENT_LEARNING_SIMILARITY_H_
#define MURAL_AGENT_LEARNING_SIMILARITY_H_

#include <vector>

#include "plans/model.h"

namespace mural::agent {

inline constexpr double kPlayerPenalty = 8.0;

double InfluenceWeight(int grid_distance);

// The difference (inverse similarity) of two constellations of grid cells. With no
// opponent in the situation the grid difference is not divided (there is nothing to
// average over): then only the count penalty and the case's own influence count.
double ConstellationDifference(const std::vector<plans::GridCell>& case_cells,
                               const std::vector<plans::GridCell>& situation);

bool Similar(const std::vector<plans::GridCell>& case_cells,
             const std::vector<plans::GridCell>& situation);

}  // namespace mural::agent

#endif  // MURAL_AGENT_LEARNING_SIMILARITY_H_
