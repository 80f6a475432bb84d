// What Fast DDS's round trips cost here, without dronegame's protocol or solver: a hub process
// (the world's part) writes one Negotiation sample to each of N answering processes (the
// planners' part) per round, each answers one Trajectories sample, and the hub waits for every
// answer before the next round, as a negotiation round does. The samples have the sizes of a
// run's (PREDICTIONS predictions of POINTS points in each negotiation, one trajectory of POINTS
// points in each answer), the topics the QoS of the control topics (configs/dds/qos.xml), the
// participants the default loopback profile. bench/dds_roundtrip.sh starts the processes and
// prints the table; each process reports the CPU it used (getrusage, every thread) over the
// measured rounds, after WARMUP rounds.
//   dds_roundtrip hub DOMAIN PROFILE PROCESSES ROUNDS WARMUP PREDICTIONS POINTS
//   dds_roundtrip answer DOMAIN PROFILE INDEX WARMUP POINTS
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "dronegame/dds/protocol.h"

using namespace dronegame::dds;
namespace msg = dronegame::msg;

namespace {

double CpuSeconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

const std::string kRequests = "bench/roundtrip/request/";
const std::string kAnswers = "bench/roundtrip/answer";

int Usage() {
  std::fprintf(stderr,
               "usage: dds_roundtrip hub DOMAIN PROFILE PROCESSES ROUNDS WARMUP PREDICTIONS POINTS\n"
               "       dds_roundtrip answer DOMAIN PROFILE INDEX WARMUP POINTS\n");
  return 2;
}

// Waits until `ok` holds (matching), at most 30 s.
template <class F>
bool AwaitMatch(F ok) {
  const auto end = After(30.0);
  while (!ok()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

int Hub(int domain, const std::string& profile, int processes, long rounds, long warmup, int predictions,
        int points) {
  Node node({domain, profile, "hub", 0});
  TrajectoriesReader answers(node, kAnswers, kControlReader);
  std::vector<std::unique_ptr<NegotiationWriter>> out;
  for (int p = 0; p < processes; ++p) {
    out.push_back(std::make_unique<NegotiationWriter>(node, kRequests + std::to_string(p), kControlWriter));
  }
  std::printf("ready\n");
  std::fflush(stdout);
  const bool matched = AwaitMatch([&] {
    if (static_cast<int>(answers.matched_participants().size()) < processes) return false;
    for (auto& w : out) {
      if (w->matched_participants().empty()) return false;
    }
    return true;
  });
  if (!matched) {
    std::fprintf(stderr, "dds_roundtrip: the answering processes did not match within 30 s\n");
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // (their readers' side too)
  msg::Negotiation m;
  m.action(msg::ACTION_ITERATE);
  m.predictions().resize(static_cast<std::size_t>(predictions));
  for (int q = 0; q < predictions; ++q) {
    m.predictions()[q].drone(q);
    m.predictions()[q].p_world().assign(3 * static_cast<std::size_t>(points), 0.5 + q);
  }
  msg::NeighbourList nl;
  nl.drone(0);
  for (int q = 0; q < predictions; ++q) {
    nl.ids().push_back(q + 1);
    nl.slots().push_back(q);
  }
  m.neighbours().push_back(nl);
  Received<msg::Trajectories> in;
  double cpu0 = 0.0;
  auto t0 = Clock::now();
  long resent = 0;
  std::vector<char> answered(static_cast<std::size_t>(processes));
  for (long r = 0; r < warmup + rounds; ++r) {
    if (r == warmup) {
      cpu0 = CpuSeconds();
      t0 = Clock::now();
      resent = 0;
    }
    m.seq(static_cast<unsigned long long>(r));
    m.message(static_cast<unsigned long long>(r + 1));
    for (auto& w : out) w->Write(m);
    std::fill(answered.begin(), answered.end(), 0);
    // Best effort, as the run's control topics: a request or answer lost is written again after
    // kResendAfter_s (the world's first repeat, protocol.h), and counted.
    int tries = 0;
    for (int got = 0; got < processes;) {
      if (!answers.Take(&in, After(kResendAfter_s))) {
        if (++tries > 50) {
          std::fprintf(stderr, "dds_roundtrip: round %ld: %d of %d answers after 50 repeats\n", r, got, processes);
          return 1;
        }
        for (int p = 0; p < processes; ++p) {
          if (!answered[p]) out[p]->Write(m), ++resent;
        }
        continue;
      }
      const int p = in.data.process();
      if (in.data.answers() != static_cast<unsigned long long>(r + 1) || p < 0 || p >= processes || answered[p]) continue;
      answered[p] = 1;
      ++got;
    }
  }
  const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
  const double cpu = CpuSeconds() - cpu0;
  m.action(msg::ACTION_END);
  for (int repeat = 0; repeat < 3; ++repeat) {
    for (auto& w : out) w->Write(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::printf("hub rounds %ld processes %d wall_s %.6f cpu_s %.6f resent %ld\n", rounds, processes, wall, cpu, resent);
  return 0;
}

int Answer(int domain, const std::string& profile, int index, long warmup, int points) {
  Node node({domain, profile, "answer-" + std::to_string(index), 3 + index, {0}});
  NegotiationReader requests(node, kRequests + std::to_string(index), kControlReader);
  TrajectoriesWriter answers(node, kAnswers, kControlWriter);
  msg::Trajectories t;
  t.process(index);
  t.items().resize(1);
  t.items()[0].drone(index);
  t.items()[0].p_world().assign(3 * static_cast<std::size_t>(points), 1.0);
  Received<msg::Negotiation> in;
  double cpu0 = -1.0;
  long answered = 0;
  for (;;) {
    if (!requests.Take(&in, After(60.0))) {
      std::fprintf(stderr, "dds_roundtrip: answer-%d heard nothing for 60 s\n", index);
      return 1;
    }
    if (in.data.action() == msg::ACTION_END) break;
    // (the measured rounds begin with round `warmup`)
    if (cpu0 < 0.0 && in.data.seq() >= static_cast<unsigned long long>(warmup)) cpu0 = CpuSeconds();
    t.answers(in.data.message());
    t.items()[0].seq(in.data.seq());
    answers.Write(t);
    if (cpu0 >= 0.0) ++answered;
  }
  std::printf("answer %d answered %ld cpu_s %.6f\n", index, answered, cpu0 < 0.0 ? 0.0 : CpuSeconds() - cpu0);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage();
  const std::string role = argv[1];
  try {
    if (role == "hub" && argc == 9) {
      return Hub(std::atoi(argv[2]), argv[3], std::atoi(argv[4]), std::atol(argv[5]), std::atol(argv[6]),
                 std::atoi(argv[7]), std::atoi(argv[8]));
    }
    if (role == "answer" && argc == 7) {
      return Answer(std::atoi(argv[2]), argv[3], std::atoi(argv[4]), std::atol(argv[5]), std::atoi(argv[6]));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dds_roundtrip: %s\n", e.what());
    return 1;
  }
  return Usage();
}
