#include "experiment/dissertation.h"

namespace mural::experiment {
namespace {

std::map<int, double> Row(double a, double b, double c, double d, double e) {
  return {{1, a}, {2, b}, {3, c}, {4, d}, {5, e}};
}

}  // namespace

std::optional<DissertationResults> DissertationResultsFor(const std::string& plan) {
  DissertationResults r;
  if (plan == "Centerpass") {  // Tables 5.6 and 5.2
    r.success_rate = {{"rl", Row(0.671, 0.517, 0.395, 0.286, 0.221)},
                      {"retrieval", Row(0.626, 0.509, 0.347, 0.289, 0.216)},
                      {"search", Row(0.042, 0.043, 0.018, 0.013, 0.018)}};
    r.cases = {{{1, "A"}, 1}, {{1, "B"}, 1}, {{2, "A"}, 1}, {{2, "B"}, 1}};
  } else if (plan == "Givengo") {  // Tables 5.10 and 5.3
    r.success_rate = {{"rl", Row(0.758, 0.554, 0.456, 0.325, 0.243)},
                      {"retrieval", Row(0.741, 0.544, 0.382, 0.306, 0.204)},
                      {"search", Row(0.673, 0.491, 0.370, 0.258, 0.196)}};
    r.cases = {{{1, "A"}, 90}, {{1, "B"}, 1}, {{2, "A"}, 770},
               {{2, "B"}, 0},  {{3, "A"}, 1}, {{3, "B"}, 9}};
  } else if (plan == "Singlepass") {  // Tables 5.14 and 5.4
    r.success_rate = {{"rl", Row(0.851, 0.676, 0.521, 0.515, 0.542)},
                      {"retrieval", Row(0.836, 0.674, 0.509, 0.539, 0.551)},
                      {"search", Row(0.901, 0.758, 0.603, 0.600, 0.638)}};
    r.cases = {{{1, "A"}, 210}, {{1, "B"}, 1}};
  } else if (plan == "UEFA_Fourwaypass") {  // Tables 5.18 and 5.5
    r.success_rate = {{"rl", Row(0.403, 0.212, 0.174, 0.119, 0.086)},
                      {"retrieval", Row(0.364, 0.194, 0.160, 0.114, 0.063)},
                      {"search", Row(0.000, 0.001, 0.000, 0.000, 0.000)}};
    r.cases = {{{1, "A"}, 1}, {{1, "B"}, 41}, {{1, "C"}, 0},   {{2, "A"}, 103},
               {{2, "B"}, 0}, {{2, "C"}, 1},  {{3, "A"}, 581}, {{3, "B"}, 0},
               {{3, "C"}, 0}, {{4, "A"}, 1},  {{4, "B"}, 0},   {{4, "C"}, 2}};
  } else {
    return std::nullopt;
  }
  return r;
}

}  // namespace mural::experiment
