#include "dronegame/core/sweeps.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <tuple>

#include "dronegame/core/error.h"

namespace dronegame {

namespace {
int ColourBySaturation(const std::vector<std::vector<int>>& neighbours,
                       const std::vector<bool>& plays, std::vector<int>* colour) {
  const int n = static_cast<int>(neighbours.size());
  // Per drone: the colours its coloured neighbours have (seen, a row of the flat table: no drone
  // takes a colour above the largest degree), how many distinct (saturation), and its playing
  // neighbours (degree). The next to colour has the largest saturation, then the largest degree,
  // then the smallest id: the top of a heap of (-saturation, -degree, id), where an entry whose
  // drone was coloured or has gained saturation since it was pushed is passed over. The storage
  // is kept between calls (one per thread): no allocation once it has grown.
  using Entry = std::tuple<int, int, int>;
  thread_local std::vector<char> seen;
  thread_local std::vector<int> saturation, degree;
  thread_local std::vector<Entry> heap;
  saturation.assign(n, 0);
  degree.assign(n, 0);
  heap.clear();
  int most = 0;
  for (int i = 0; i < n; ++i) {
    if (!plays[i]) continue;
    for (int j : neighbours[i]) degree[i] += plays[j] ? 1 : 0;
    most = std::max(most, degree[i]);
  }
  const std::size_t row = static_cast<std::size_t>(most) + 1;
  seen.assign(static_cast<std::size_t>(n) * row, 0);
  const auto later = [](const Entry& a, const Entry& b) { return a > b; };  // a min-heap of keys
  for (int i = 0; i < n; ++i) {
    if (plays[i]) heap.push_back({0, -degree[i], i});
  }
  std::make_heap(heap.begin(), heap.end(), later);
  int colours = 0;
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), later);
    const auto [minus_saturation, minus_degree, i] = heap.back();
    heap.pop_back();
    if ((*colour)[i] >= 0 || -minus_saturation != saturation[i]) continue;  // passed over
    const char* taken = seen.data() + static_cast<std::size_t>(i) * row;
    int c = 0;
    while (taken[c]) ++c;  // at most degree[i] colours are taken: c <= most
    (*colour)[i] = c;
    colours = std::max(colours, c + 1);
    for (int j : neighbours[i]) {
      if (!plays[j] || (*colour)[j] >= 0) continue;
      char& s = seen[static_cast<std::size_t>(j) * row + static_cast<std::size_t>(c)];
      if (s) continue;
      s = 1;
      ++saturation[j];
      heap.push_back({-saturation[j], -degree[j], j});
      std::push_heap(heap.begin(), heap.end(), later);
    }
  }
  return colours;
}
}  // namespace

int ColourGraph(const std::vector<std::vector<int>>& neighbours, const std::vector<bool>& plays,
                std::vector<int>* colour, Colouring order) {
  const int n = static_cast<int>(neighbours.size());
  colour->assign(n, -1);
  if (order == Colouring::kSaturation) return ColourBySaturation(neighbours, plays, colour);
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

namespace {
/// Whether a[k] and b[k] come within sqrt(r2) for some k in [first, end).
inline bool AnyWithin(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double r2,
                      std::size_t first, std::size_t end) {
  for (std::size_t k = first; k < end; ++k) {
    if ((a[k] - b[k]).squaredNorm() < r2) return true;
  }
  return false;
}
/// Whether two predictions come within `reach` at the same grid instant.
bool WithinReach(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double reach) {
  return AnyWithin(a, b, reach * reach, 0, std::min(a.size(), b.size()));
}
/// Whether the same-instant points of two stretches can be within sqrt(r2): false only if their
/// boxes are farther apart. The gap of the boxes is at most the distance of any two of their
/// points axis by axis, and rounding keeps that order up to a few ulps, which the margin covers:
/// the stretches skipped have no pair within reach.
bool StretchesMayMeet(const Box& a, const Box& b, double r2) {
  const Vec3 gap = (b.lo - a.hi).cwiseMax(a.lo - b.hi).cwiseMax(0.0);
  return !(gap.squaredNorm() >= r2 * (1.0 + 1e-12));
}
/// WithinReach, the instants of the stretches whose boxes are apart skipped (the same answer).
bool WithinReach(const std::vector<Vec3>& a, std::span<const Box> sa, const std::vector<Vec3>& b,
                 std::span<const Box> sb, double reach) {
  const double r2 = reach * reach;
  const std::size_t n = std::min(a.size(), b.size());
  const std::size_t stretches = std::min(sa.size(), sb.size());
  for (std::size_t s = 0; s < stretches; ++s) {
    if (StretchesMayMeet(sa[s], sb[s], r2) &&
        AnyWithin(a, b, r2, s * kStretchPoints, std::min(n, (s + 1) * kStretchPoints))) {
      return true;
    }
  }
  return false;
}
/// How far prediction `now` is from `then` (the largest change of a grid point; Candidates::moved):
/// 0 if both are empty (nobody's neighbour then or now), inf if they differ in length or a
/// distance is not a number (a point not finite then or now, where the same-instant tests said
/// nothing).
double MovedSince(const std::vector<Vec3>& now, const std::vector<Vec3>& then) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  if (now.size() != then.size()) return kInf;
  double moved = 0.0;
  for (std::size_t k = 0; k < now.size(); ++k) {
    const double d = (now[k] - then[k]).norm();
    if (std::isnan(d)) return kInf;
    moved = std::max(moved, d);
  }
  return moved;
}

/// Whether candidate c of drone i (a playing drone) is within `reach` of it now: the test made
/// when the candidates were found or carried (Candidates::near) if neither changed since, else
/// the test of the current predictions.
bool CandidateWithin(const Candidates& cand, std::span<const std::vector<Vec3>* const> live, int i,
                     std::size_t c, double reach) {
  const int j = cand.lists[i][c];
  if (!cand.changed[i] && !cand.changed[j]) return cand.near[i][c] != 0;
  return WithinReach(*live[i], *live[j], reach);
}
}  // namespace

void StretchBoxes(const std::vector<Vec3>& p, std::vector<Box>* out) {
  out->clear();
  for (std::size_t first = 0; first < p.size(); first += kStretchPoints) {
    Box b{p[first], p[first]};
    const std::size_t end = std::min(p.size(), first + kStretchPoints);
    bool finite = p[first].allFinite();
    for (std::size_t k = first + 1; k < end; ++k) {
      b.lo = b.lo.cwiseMin(p[k]);
      b.hi = b.hi.cwiseMax(p[k]);
      finite = finite && p[k].allFinite();
    }
    // A point not finite: a box of NaN, never apart (its instants are tested one by one).
    if (!finite) b.lo = b.hi = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
    out->push_back(b);
  }
}

long long NeighbourIndex::Key(int x, int y, int z) const {
  // 21 bits per axis: cells of >= 1 m cover +-1000 km.
  auto b = [](int v) { return static_cast<long long>(v + (1 << 20)) & ((1LL << 21) - 1); };
  return (b(x) << 42) | (b(y) << 21) | b(z);
}

void NeighbourIndex::Build(std::span<const std::vector<Vec3>* const> live, double reach,
                           ParallelFor* parallel) {
  live_ = live;
  reach_ = reach;
  cell_ = std::max(2.0 * reach, 1.0);
  const int n = static_cast<int>(live.size());
  boxes_.assign(n, Box{});
  stretches_.resize(n);
  cells_.clear();
  oversize_.clear();
  // Each prediction's boxes (its own: in parallel), then the grid cells in id order.
  const auto finite = [&](int j) { return boxes_[j].lo.allFinite() && boxes_[j].hi.allFinite(); };
  ForEach(parallel, n, [&](int j) {
    stretches_[j].clear();  // (only an indexed prediction has them)
    if (!live[j] || live[j]->empty()) return;
    boxes_[j] = BoundingBox(*live[j]);
    if (finite(j)) StretchBoxes(*live[j], &stretches_[j]);
  });
  for (int j = 0; j < n; ++j) {
    if (!live[j] || live[j]->empty()) continue;
    const Box& b = boxes_[j];
    // A prediction that is not finite is nobody's neighbour (its drone falls back).
    if (!finite(j)) continue;
    const Eigen::Array3d lo_c = (b.lo.array() / cell_).floor(), hi_c = (b.hi.array() / cell_).floor();
    if (((hi_c - lo_c) > 64.0).any() || (lo_c.abs() > 1e6).any() || (hi_c.abs() > 1e6).any()) {
      oversize_.push_back(j);  // far out or huge: tested against every query
      continue;
    }
    const Eigen::Vector3i lo = lo_c.cast<int>(), hi = hi_c.cast<int>();
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) cells_.push_back({Key(x, y, z), j});
  }
  std::sort(cells_.begin(), cells_.end());
}

void NeighbourIndex::Query(int i, const std::vector<Vec3>& p, std::vector<int>* out) const {
  out->clear();
  if (p.empty()) return;
  const Box b = BoundingBox(p);
  if (!b.lo.allFinite() || !b.hi.allFinite()) return;
  // Each thread's own marks (queries may run at once): seen[j] == query when j was tested by
  // this query already (a box covers several cells).
  thread_local std::vector<unsigned> seen;
  thread_local unsigned query = 0;
  // The query's stretches: its own from the index when p is the indexed prediction of i.
  thread_local std::vector<Box> computed;
  const bool indexed = i >= 0 && i < static_cast<int>(live_.size()) && live_[i] == &p &&
                       !stretches_[i].empty();
  if (!indexed) StretchBoxes(p, &computed);
  const std::vector<Box>& stretches = indexed ? stretches_[i] : computed;
  if (seen.size() < live_.size()) seen.resize(live_.size(), 0);
  if (++query == 0) {  // wrapped: forget every mark
    std::fill(seen.begin(), seen.end(), 0);
    query = 1;
  }
  auto consider = [&](int j) {
    if (seen[j] == query) return;
    seen[j] = query;
    if (j != i && b.Overlaps(boxes_[j], reach_) &&
        WithinReach(p, stretches, *live_[j], stretches_[j], reach_)) {
      out->push_back(j);
    }
  };
  for (int j : oversize_) consider(j);
  const Eigen::Array3d lo_c = ((b.lo.array() - reach_) / cell_).floor();
  const Eigen::Array3d hi_c = ((b.hi.array() + reach_) / cell_).floor();
  if (((hi_c - lo_c) > 64.0).any() || (lo_c.abs() > 1e6).any() || (hi_c.abs() > 1e6).any()) {
    // A huge query: every indexed prediction is a candidate.
    for (const auto& c : cells_) consider(c.second);
  } else {
    const Eigen::Vector3i lo = lo_c.cast<int>(), hi = hi_c.cast<int>();
    for (int x = lo.x(); x <= hi.x(); ++x)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int z = lo.z(); z <= hi.z(); ++z) {
          const long long key = Key(x, y, z);
          auto it = std::lower_bound(cells_.begin(), cells_.end(), std::make_pair(key, -1));
          for (; it != cells_.end() && it->first == key; ++it) consider(it->second);
        }
  }
  std::sort(out->begin(), out->end());
}

void MemberNeighbours(const SweepInputs& in, std::span<const int> members,
                      std::vector<std::vector<OpponentView>>* out,
                      const Candidates* candidates) {
  const int n = static_cast<int>(in.live.size());
  out->resize(n);
  for (auto& l : *out) l.clear();
  const double reach = kNeighbourReach * in.margin;
  const int count = static_cast<int>(members.size());
  std::vector<int> exact;  // members whose candidates may have missed someone
  if (!in.views && candidates) {
    for (int i : members) {
      if (candidates->Stale(i)) exact.push_back(i);
    }
    ForEach(in.parallel, count, [&](int q) {
      const int i = members[q];
      if (candidates->Stale(i)) return;
      const std::vector<int>& list = candidates->lists[i];
      for (std::size_t c = 0; c < list.size(); ++c) {
        const int j = list[c];
        if (in.live[j] && CandidateWithin(*candidates, in.live, i, c, reach)) {
          (*out)[i].push_back({j, in.live[j]});
        }
      }
    });
    if (exact.empty()) return;
    members = exact;
  }
  if (!in.views) {
    NeighbourIndex index;
    index.Build(in.live, reach, in.parallel);
    ForEach(in.parallel, static_cast<int>(members.size()), [&](int q) {
      const int i = members[q];
      thread_local std::vector<int> ids;
      index.Query(i, *in.live[i], &ids);
      for (int j : ids) (*out)[i].push_back({j, in.live[j]});
    });
    return;
  }
  // Every receiver's view lists nearly every drone (the fault model's messages are all to all):
  // each live prediction's box once, not once per receiver (at 1000 drones, 65% of a run's CPU
  // went to the boxes); a fixed view brings its own (CommMedium, shared by its receivers).
  std::vector<Box> live_boxes(n);
  ForEach(in.parallel, n, [&](int j) {
    if (in.live[j] && !in.live[j]->empty()) live_boxes[j] = BoundingBox(*in.live[j]);
  });
  ForEach(in.parallel, count, [&](int q) {
    const int i = members[q];
    const std::vector<Vec3>& own = *in.live[i];
    const Box& box = live_boxes[i];
    for (const LinkView& v : (*in.views)[i]) {
      if (v.live && !(*in.plays)[v.id]) continue;
      const std::vector<Vec3>* p = v.live ? in.live[v.id] : v.p_world;
      if (!p || p->empty()) continue;
      if (box.Overlaps(v.live ? live_boxes[v.id] : *v.box, reach) && WithinReach(own, *p, reach)) {
        (*out)[i].push_back({v.id, p});
      }
    }
  });
}

bool AnswersAlready(const SweepRecord& record, int i, std::span<const OpponentView> neighbours) {
  if (!record.converged[i] || record.played_at[i] == 0) return false;
  const std::vector<int>& with = record.played_with[i];
  if (with.size() != neighbours.size()) return false;
  for (std::size_t q = 0; q < neighbours.size(); ++q) {
    const int j = neighbours[q].id;
    if (j != with[q] || record.changed_at[j] >= record.played_at[i]) return false;
  }
  return true;
}

void GapChecks(const SweepRecord* record, const std::vector<std::vector<OpponentView>>& lists,
               const std::vector<bool>& plays, std::vector<char>* check, ParallelFor* parallel) {
  const int n = static_cast<int>(plays.size());
  check->assign(n, 0);
  ForEach(parallel, n, [&](int i) {
    if (!plays[i]) return;
    bool needed = !record || !record->converged[i];
    const std::vector<int>* with = record ? &record->played_with[i] : nullptr;
    for (std::size_t q = 0; !needed && q < lists[i].size(); ++q) {
      const int j = lists[i][q].id;
      needed = record->changed_at[j] >= record->played_at[i] ||
               !std::binary_search(with->begin(), with->end(), j);
    }
    (*check)[i] = needed ? 1 : 0;
  });
}

void Candidates::TestNearAll(const SweepInputs& in) {
  const int n = static_cast<int>(lists.size());
  const double reach = kNeighbourReach * in.margin;
  const auto tested = [&](int i) { return in.live[i] && (*in.plays)[i]; };
  // The pairs to a candidate of larger id first, then the others from their partner's answer
  // (lists are ascending; a partner not tested, or whose list misses i, is tested here).
  ForEach(in.parallel, n, [&](int i) {
    near[i].clear();
    if (!tested(i)) return;
    for (int j : lists[i]) near[i].push_back(j > i && WithinReach(*in.live[i], *in.live[j], reach));
  });
  ForEach(in.parallel, n, [&](int i) {
    if (!tested(i)) return;
    const std::vector<int>& list = lists[i];
    for (std::size_t c = 0; c < list.size() && list[c] < i; ++c) {
      const int j = list[c];
      const std::vector<int>& other = lists[j];
      const auto at = std::lower_bound(other.begin(), other.end(), i);
      near[i][c] = tested(j) && at != other.end() && *at == i
                       ? near[j][static_cast<std::size_t>(at - other.begin())]
                       : WithinReach(*in.live[i], *in.live[j], reach);
    }
  });
}

void CarryCandidates(const SweepInputs& in, SweepRecord* record) {
  Candidates& c = record->candidates;
  const std::size_t n = in.live.size();
  if (!record->has_candidates || c.start.size() != n ||
      c.slack != (kCandidateReach - kNeighbourReach) * in.margin) {  // (found at this margin)
    record->has_candidates = false;
    return;
  }
  // How far each seen prediction is from the one the candidates were found with, instant by
  // instant (the period's new roll-outs, a shifted horizon: the argument needs only the same
  // index in both).
  constexpr double kInf = std::numeric_limits<double>::infinity();
  c.most_moved = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    // A drone seen then and not now, or now and not then, is in the wrong lists: new ones.
    const double moved = in.live[i] ? MovedSince(*in.live[i], c.start[i])
                                    : (c.start[i].empty() ? 0.0 : kInf);
    c.moved[i] = moved;
    c.most_moved = std::max(c.most_moved, moved);
  }
  record->has_candidates = c.Hold();
  if (!record->has_candidates) return;
  // The players' same-instant tests against the predictions now, as new candidates have them
  // (every candidate is seen now: a drone seen then and not now carried nothing).
  std::fill(c.changed.begin(), c.changed.end(), 0);
  c.TestNearAll(in);
}

SolveSummary RunSweeps(const SolverOptions& options, int max_sweeps, const SweepInputs& in,
                       SweepPlayers* players, SweepRecord* record, bool resume) {
  DG_CHECK(max_sweeps >= 1, "max_sweeps must be >= 1");
  DG_CHECK(!resume || record, "only a record's sweeps can resume");
  const int n = static_cast<int>(in.live.size());
  const std::vector<bool>& plays = *in.plays;
  SolveSummary s;
  s.attempts = 1;
  s.relaxation = 0.0;
  s.termination = Termination::kMaxIterations;
  std::vector<std::vector<int>> graph;
  std::vector<int> colour;
  std::vector<std::vector<int>> classes;
  std::vector<std::vector<OpponentView>> neighbours;
  std::vector<ResponseReport> reports(n);
  SweepRecord own;
  SweepRecord& rec = record ? *record : own;
  Candidates& candidates = rec.candidates;
  const bool jacobi = options.schedule == SweepSchedule::kJacobi;
  std::vector<int>& iterations = rec.iterations;
  std::vector<Termination>& last = rec.last;
  int& order = rec.order;
  // Drone i is seen through another prediction than before (its planner was lost, the caller
  // predicts it now): it changed at `order`, and the candidates no longer know how far it moved.
  const auto seen_anew = [&](int i) {
    rec.changed_at[i] = order;
    if (!jacobi) {
      candidates.changed[i] = 1;
      candidates.moved[i] = std::numeric_limits<double>::infinity();
      candidates.most_moved = std::numeric_limits<double>::infinity();
    }
  };
  if (resume) {
    DG_CHECK(static_cast<int>(rec.seen.size()) == n && static_cast<int>(rec.played_at.size()) == n,
             "the sweeps resume from another record");
    // A drone seen differently since the sweeps stopped (lost in the gap check) changed, after
    // every class played so far.
    bool lost = false;
    for (int i = 0; i < n; ++i) {
      if (in.live[i] == rec.seen[i]) continue;
      if (!lost) ++order;
      lost = true;
      seen_anew(i);
    }
  } else {
    rec.played_at.assign(n, 0);
    rec.changed_at.assign(n, 0);
    rec.converged.assign(n, 0);
    rec.played_with.assign(n, {});
    iterations.assign(n, 0);
    last.assign(n, Termination::kConverged);
    order = 0;
    rec.sweeps = 0;
    if (!jacobi) CarryCandidates(in, &rec);  // (a Jacobi sweep keeps none: cleared below)
  }
  std::vector<std::vector<Vec3>>& start = candidates.start;
  std::vector<std::vector<Vec3>> before, snapshot;
  std::vector<int> playing;
  std::vector<const std::vector<Vec3>*> seen_before;  // in.live before a round
  std::vector<const std::vector<Vec3>*> snapshot_live;
  for (int sweep = rec.sweeps; sweep < max_sweeps; ++sweep) {
    // The graph among the drones that play, from the predictions at the sweep's start.
    if (jacobi) {
      // One class of everyone, answering the sweep's starting predictions (a snapshot).
      classes.assign(1, {});
      snapshot.resize(n);
      snapshot_live.assign(n, nullptr);
      for (int i = 0; i < n; ++i) {
        if (plays[i]) classes[0].push_back(i);
        if (in.live[i]) {
          snapshot[i] = *in.live[i];
          snapshot_live[i] = &snapshot[i];
        }
      }
      s.colours = 1;
      rec.has_candidates = false;
    } else {
      // The candidates found in an earlier sweep (of this period or, CarryCandidates, of one
      // before) still hold every pair within kNeighbourReach while no two drones have moved by
      // more than their slack together since; else new candidates from the sweep's start (every
      // seen drone).
      const bool reuse = rec.has_candidates && candidates.Hold();
      rec.has_candidates = true;
      const double reach = kNeighbourReach * in.margin;
      if (!reuse) {
        NeighbourIndex index;
        index.Build(in.live, kCandidateReach * in.margin, in.parallel);
        candidates.lists.resize(n);
        candidates.moved.assign(n, 0.0);
        candidates.most_moved = 0.0;
        candidates.slack = (kCandidateReach - kNeighbourReach) * in.margin;
        candidates.near.resize(n);
        candidates.changed.assign(n, 0);
        start.resize(n);
        ForEach(in.parallel, n, [&](int i) {
          std::vector<int>& list = candidates.lists[i];
          list.clear();
          start[i].clear();  // (a later period compares with it: not seen here, nothing to keep)
          if (in.live[i]) {
            start[i] = *in.live[i];
            index.Query(i, *in.live[i], &list);
          }
        });
        candidates.TestNearAll(in);
      }
      // The colouring's graph among the drones that play.
      graph.resize(n);
      ForEach(in.parallel, n, [&](int i) {
        graph[i].clear();
        if (!in.live[i] || !plays[i]) return;
        const std::vector<int>& list = candidates.lists[i];
        for (std::size_t c = 0; c < list.size(); ++c) {
          const int j = list[c];
          if (plays[j] && in.live[j] && CandidateWithin(candidates, in.live, i, c, reach)) {
            graph[i].push_back(j);
          }
        }
      });
      s.colours = ColourGraph(graph, plays, &colour, options.colouring);
      classes.assign(s.colours, {});
      for (int i = 0; i < n; ++i) {
        if (colour[i] >= 0) classes[colour[i]].push_back(i);
      }
    }
    const SweepInputs from{jacobi ? std::span<const std::vector<Vec3>* const>(snapshot_live) : in.live,
                           in.plays, in.views, in.margin, in.parallel};
    double largest = 0.0;
    bool finite = true;
    for (const std::vector<int>& all : classes) {
      MemberNeighbours(from, all, &neighbours, jacobi ? nullptr : &candidates);
      // After the first sweep only the drones whose last best response no longer answers what
      // they see play again (AnswersAlready); the others would start from a converged plan
      // against the same predictions.
      playing.clear();
      for (int i : all) {
        reports[i] = ResponseReport{};
        if (sweep == 0 || !AnswersAlready(rec, i, neighbours[i])) playing.push_back(i);
      }
      const std::vector<int>& members = playing;
      if (members.empty()) continue;
      before.resize(members.size());
      for (std::size_t q = 0; q < members.size(); ++q) before[q] = *in.live[members[q]];
      seen_before.assign(in.live.begin(), in.live.end());
      players->Play(members, neighbours, &reports);
      ++order;
      // A drone lost during the round (a planner process gone, every drone it hosted) is seen
      // from now on as the caller predicts it: another prediction, whether it played or not.
      for (int i = 0; i < n; ++i) {
        if (in.live[i] != seen_before[i]) seen_anew(i);
      }
      for (std::size_t q = 0; q < members.size(); ++q) {
        const int i = members[q];
        rec.played_at[i] = order;
        rec.converged[i] = reports[i].termination == Termination::kConverged;
        rec.played_with[i].clear();
        for (const OpponentView& o : neighbours[i]) rec.played_with[i].push_back(o.id);
        if (!in.live[i] || *in.live[i] != before[q]) {
          rec.changed_at[i] = order;
          if (!jacobi) {
            // How far its prediction moved since the candidates were found (Candidates).
            const double moved = in.live[i] ? MovedSince(*in.live[i], start[i])
                                            : std::numeric_limits<double>::infinity();
            candidates.moved[i] = moved;
            candidates.changed[i] = 1;
            candidates.most_moved = std::max(candidates.most_moved, moved);
          }
        }
      }
      for (int i : members) {
        const ResponseReport& r = reports[i];
        iterations[i] += r.iterations;
        last[i] = r.termination;
        if (!std::isfinite(r.decrease)) finite = false;
        largest = std::max(largest, r.decrease);
      }
    }
    rec.sweeps = sweep + 1;
    s.residual = finite ? largest : std::numeric_limits<double>::infinity();
    if (finite && largest <= kSweepStopRatio * options.tolerance) {
      s.termination = Termination::kConverged;
      break;
    }
  }
  s.sweeps = rec.sweeps;
  rec.seen.assign(in.live.begin(), in.live.end());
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
