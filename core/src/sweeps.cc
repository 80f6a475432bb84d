#include "dronegame/core/sweeps.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "dronegame/core/error.h"

namespace dronegame {

int ColourGraph(const std::vector<std::vector<int>>& neighbours, const std::vector<bool>& plays,
                std::vector<int>* colour) {
  const int n = static_cast<int>(neighbours.size());
  colour->assign(n, -1);
  std::vector<char> taken;
  int colours = 0;
  for (int i = 0; i < n; ++i) {
    if (!plays[i]) continue;
    taken.assign(colours + 1, 0);
    for (int j : neighbours[i]) {
      if (j < i && (*colour)[j] >= 0) taken[(*colour)[j]] = 1;
    }
    int c = 0;
    while (taken[c]) ++c;
    (*colour)[i] = c;
    colours = std::max(colours, c + 1);
  }
  return colours;
}

void MemberNeighbours(const SweepInputs& in, std::span<const int> members,
                      std::vector<std::vector<OpponentView>>* out) {
  const int n = static_cast<int>(in.live.size());
  out->resize(n);
  for (auto& l : *out) l.clear();
  std::vector<Box> boxes(n);
  std::vector<char> has_box(n, 0);
  for (int j = 0; j < n; ++j) {
    if (in.live[j] && !in.live[j]->empty()) {
      boxes[j] = BoundingBox(*in.live[j]);
      has_box[j] = 1;
    }
  }
  for (int i : members) {
    std::vector<OpponentView>& list = (*out)[i];
    if (!in.views) {
      for (int j = 0; j < n; ++j) {
        if (j != i && has_box[j] && boxes[i].Overlaps(boxes[j], in.margin)) {
          list.push_back({j, in.live[j]});
        }
      }
      continue;
    }
    for (const LinkView& v : (*in.views)[i]) {
      if (v.live && !(*in.plays)[v.id]) continue;
      const std::vector<Vec3>* p = v.live ? in.live[v.id] : v.p_world;
      const Box b = v.live ? boxes[v.id] : BoundingBox(*p);
      if (boxes[i].Overlaps(b, in.margin)) list.push_back({v.id, p});
    }
  }
}

SolveSummary RunSweeps(const SolverOptions& options, int max_sweeps, const SweepInputs& in,
                       SweepPlayers* players) {
  DG_CHECK(max_sweeps >= 1, "max_sweeps must be >= 1");
  const int n = static_cast<int>(in.live.size());
  const std::vector<bool>& plays = *in.plays;
  SolveSummary s;
  s.attempts = 1;
  s.relaxation = 0.0;
  s.termination = Termination::kMaxIterations;
  std::vector<int> iterations(n, 0);
  std::vector<Termination> last(n, Termination::kConverged);
  std::vector<const std::vector<Vec3>*> seen(n);
  std::vector<std::vector<int>> graph;
  std::vector<int> colour;
  std::vector<std::vector<int>> classes;
  std::vector<std::vector<OpponentView>> neighbours;
  std::vector<ResponseReport> reports(n);
  for (int sweep = 0; sweep < max_sweeps; ++sweep) {
    // The graph among the drones that play, from the predictions at the sweep's start.
    for (int i = 0; i < n; ++i) seen[i] = plays[i] ? in.live[i] : nullptr;
    FindNeighbourIds(seen, in.margin, &graph);
    s.colours = ColourGraph(graph, plays, &colour);
    classes.assign(s.colours, {});
    for (int i = 0; i < n; ++i) {
      if (colour[i] >= 0) classes[colour[i]].push_back(i);
    }
    double largest = 0.0;
    bool finite = true;
    for (const std::vector<int>& members : classes) {
      MemberNeighbours(in, members, &neighbours);
      for (int i : members) reports[i] = ResponseReport{};
      players->Play(members, neighbours, &reports);
      for (int i : members) {
        const ResponseReport& r = reports[i];
        iterations[i] += r.iterations;
        last[i] = r.termination;
        if (!std::isfinite(r.decrease)) finite = false;
        largest = std::max(largest, r.decrease);
      }
    }
    s.sweeps = sweep + 1;
    s.residual = finite ? largest : std::numeric_limits<double>::infinity();
    if (finite && largest <= options.tolerance) {
      s.termination = Termination::kConverged;
      break;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (!plays[i]) continue;
    s.iterations = std::max(s.iterations, iterations[i]);
    if (last[i] == Termination::kMaxIterations) ++s.unconverged_drones;
    if (last[i] == Termination::kDiverged) ++s.diverged_drones;
    s.termination = Worse(s.termination, last[i] == Termination::kDiverged ? Termination::kDiverged
                                                                         : Termination::kConverged);
  }
  return s;
}

void RecordNashGap(std::span<const double> gaps, const std::vector<bool>& plays,
                   const SolverOptions& options, SolveSummary* s) {
  double largest = -1.0;
  int above = 0;
  for (std::size_t i = 0; i < gaps.size(); ++i) {
    if (!plays[i]) continue;
    const double g = std::isfinite(gaps[i]) ? gaps[i] : std::numeric_limits<double>::infinity();
    largest = std::max(largest, g);
    if (!(g <= options.tolerance)) ++above;
  }
  s->nash_gap = largest >= 0.0 ? largest : std::nan("");
  s->gap_unconverged_drones = above;
  if (options.method == SolverMethod::kNewton && s->termination != Termination::kDiverged) {
    s->termination = above == 0 ? Termination::kConverged : Termination::kMaxIterations;
    s->unconverged_drones = above;
  }
}

}  // namespace dronegame
