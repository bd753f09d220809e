#include "sim/protocol/field.h"

#include <map>
#include <memory>
#include <mutex>

#include "absl/strings/str_cat.h"

namespace mural::protocol {
namespace {

std::vector<Landmark> MakeLandmarks(double goal_width) {
  const double L = kPitchHalfLength, W = kPitchHalfWidth, M = 5.0;  // M: pitch margin
  const double post = goal_width / 2, pen_x = L - 16.5, pen_y = 40.32 / 2;
  std::vector<Landmark> v;
  auto add = [&](std::string id, double x, double y, bool goal = false) {
    v.push_back(Landmark{std::move(id), goal, Eigen::Vector2d(x, y)});
  };
  add("c", 0, 0);
  add("c t", 0, -W);
  add("c b", 0, W);
  add("l t", -L, -W);
  add("l b", -L, W);
  add("r t", L, -W);
  add("r b", L, W);
  add("g l b", -L, post);
  add("l", -L, 0, /*goal=*/true);
  add("g l t", -L, -post);
  add("g r b", L, post);
  add("r", L, 0, /*goal=*/true);
  add("g r t", L, -post);
  add("p l b", -pen_x, pen_y);
  add("p l c", -pen_x, 0);
  add("p l t", -pen_x, -pen_y);
  add("p r b", pen_x, pen_y);
  add("p r c", pen_x, 0);
  add("p r t", pen_x, -pen_y);
  for (const char* side : {"t", "b"}) {
    const double y = side[0] == 't' ? -(W + M) : W + M;
    add(absl::StrCat(side, " 0"), 0, y);
    for (int x = 10; x <= 50; x += 10) add(absl::StrCat(side, " r ", x), x, y);
    for (int x = 10; x <= 50; x += 10) add(absl::StrCat(side, " l ", x), -x, y);
  }
  for (const char* side : {"r", "l"}) {
    const double x = side[0] == 'r' ? L + M : -(L + M);
    add(absl::StrCat(side, " 0"), x, 0);
    for (int y = 10; y <= 30; y += 10) add(absl::StrCat(side, " t ", y), x, -y);
    for (int y = 10; y <= 30; y += 10) add(absl::StrCat(side, " b ", y), x, y);
  }
  return v;
}

}  // namespace

const std::vector<Landmark>& Landmarks(double goal_width) {
  // One table per goal width (a parameter); built once, then shared read-only.
  static std::mutex mu;
  static std::map<double, std::unique_ptr<std::vector<Landmark>>>* tables =
      new std::map<double, std::unique_ptr<std::vector<Landmark>>>();
  std::lock_guard<std::mutex> lock(mu);
  auto& slot = (*tables)[goal_width];
  if (!slot) slot = std::make_unique<std::vector<Landmark>>(MakeLandmarks(goal_width));
  return *slot;
}

const std::vector<Line>& Lines() {
  static const std::vector<Line>* lines = new std::vector<Line>{
      {"l", {-kPitchHalfLength, -kPitchHalfWidth}, {-kPitchHalfLength, kPitchHalfWidth}},
      {"r", {kPitchHalfLength, -kPitchHalfWidth}, {kPitchHalfLength, kPitchHalfWidth}},
      {"t", {-kPitchHalfLength, -kPitchHalfWidth}, {kPitchHalfLength, -kPitchHalfWidth}},
      {"b", {-kPitchHalfLength, kPitchHalfWidth}, {kPitchHalfLength, kPitchHalfWidth}},
  };
  return *lines;
}

}  // namespace mural::protocol
