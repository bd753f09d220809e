// A bounded series of (trials done, successes of them) points: the running success rate of
// one phase and opponent count as its results come in, for the dashboard's running RL
// curves (Figs. 5.1-5.4). At most `max_points` points, spread over the whole run: a point
// closer than the current spacing to the one before replaces that one, and when the series
// is full every other point is dropped and the spacing doubles. The first and the latest
// point are always kept, so the curve starts where the run started and ends where it is.
//
//   RateSeries s(128);
//   s.Add(done, successes);   // done only grows
//   for (const RateSeries::Point& p : s.points()) ... p.done, p.successes ...
//
// Not thread-safe: its owner's lock guards it (JobLive, under the coordinator's mutex).
#ifndef MURAL_COORDINATOR_RATE_SERIES_H_
#define MURAL_COORDINATOR_RATE_SERIES_H_

#include <cstddef>
#include <vector>

namespace mural::coordinator {

class RateSeries {
 public:
  struct Point {
    int done = 0, successes = 0;
    bool operator==(const Point&) const = default;
  };

  // max_points: at least 2.
  explicit RateSeries(size_t max_points = 128) : max_points_(max_points < 2 ? 2 : max_points) {}

  // The count after more results: `done` is not less than the last point's (a smaller one
  // is ignored, and so is a repeat of the last point).
  void Add(int done, int successes) {
    if (!points_.empty()) {
      Point& last = points_.back();
      if (done <= last.done) {
        if (done == last.done) last.successes = successes;
        return;
      }
      // Closer than the spacing to the point before the last: the last one moves on.
      if (points_.size() >= 2 && done - points_[points_.size() - 2].done < spacing_) {
        last = {done, successes};
        return;
      }
    }
    points_.push_back({done, successes});
    if (points_.size() > max_points_) Thin();
  }

  const std::vector<Point>& points() const { return points_; }

 private:
  // Every other point dropped (the first and the last kept), the spacing doubled.
  void Thin() {
    std::vector<Point> kept;
    for (size_t i = 0; i < points_.size(); i += 2) kept.push_back(points_[i]);
    if (kept.back().done != points_.back().done) kept.push_back(points_.back());
    points_ = std::move(kept);
    spacing_ *= 2;
  }

  size_t max_points_;
  int spacing_ = 1;  // trials between kept points, at least
  std::vector<Point> points_;
};

}  // namespace mural::coordinator

#endif  // MURAL_COORDINATOR_RATE_SERIES_H_
