#include "agent/learning/similarity.h"

#include <algorithm>
#include <cstdlib>

#include "Eigen/Core"

namespace mural::agent {
namespace {

// Both constellations' influences on one grid covering them (plus the 2-cell reach).
struct Grids {
  Eigen::MatrixXd a, b;
};

Grids Rasterize(const std::vector<plans::GridCell>& x, const std::vector<plans::GridCell>& y) {
  int min_x = 0, max_x = 0, min_y = 0, max_y = 0;
  bool first = true;
  for (const auto* cells : {&x, &y}) {
    for (const plans::GridCell& c : *cells) {
      if (first) {
        min_x = max_x = c.x;
        min_y = max_y = c.y;
        first = false;
      }
      min_x = std::min(min_x, c.x), max_x = std::max(max_x, c.x);
      min_y = std::min(min_y, c.y), max_y = std::max(max_y, c.y);
    }
  }
  const int w = max_x - min_x + 5, h = max_y - min_y + 5;
  Grids g{Eigen::MatrixXd::Zero(w, h), Eigen::MatrixXd::Zero(w, h)};
  auto spread = [&](const std::vector<plans::GridCell>& cells, Eigen::MatrixXd* m) {
    for (const plans::GridCell& c : cells) {
      for (int dx = -2; dx <= 2; ++dx) {
        for (int dy = -2; dy <= 2; ++dy) {
          (*m)(c.x - min_x + 2 + dx, c.y - min_y + 2 + dy) +=
              InfluenceWeight(std::max(std::abs(dx), std::abs(dy)));
        }
      }
    }
  };
  spread(x, &g.a);
  spread(y, &g.b);
  return g;
}

}  // namespace

double InfluenceWeight(int d) {
  if (d < 0 || d > 2) return 0;
  return 1.0 / (0.5 - 0.75 * d + 2.25 * d * d);  // Eq. 3.1 and 3.2
}

double ConstellationDifference(const std::vector<plans::GridCell>& case_cells,
                               const std::vector<plans::GridCell>& situation) {
  if (case_cells.empty() && situation.empty()) return 0;
  const Grids g = Rasterize(case_cells, situation);
  const double total = (g.a - g.b).cwiseAbs().sum();
  const double n = static_cast<double>(situation.size());
  const double average = n > 0 ? total / n : total;
  const double count_gap = std::abs(static_cast<double>(case_cells.size()) - n);
  return average + kPlayerPenalty * count_gap;
}

bool Similar(const std::vector<plans::GridCell>& case_cells,
             const std::vector<plans::GridCell>& situation) {
  if (case_cells.empty()) return true;
  return ConstellationDifference(case_cells, situation) <=
         kPlayerPenalty * static_cast<double>(case_cells.size());
}

}  // namespace mural::agent
