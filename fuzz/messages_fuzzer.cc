// libFuzzer target: every message a process takes, as CDR bytes from the wire, through the
// generated deserialiser and then the checks of dds/convert.h. A sample either deserialises and
// passes or fails the checks; a crash, an over-read (address sanitizer) or undefined behaviour is
// a bug. Built and run by bench/fuzz.sh.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include <fastrtps/rtps/common/SerializedPayload.h>

#include "dronegame/dds/convert.h"

namespace {
using namespace dronegame;
using namespace dronegame::dds;

template <class PubSubType, class T>
bool Deserialize(const std::uint8_t* data, std::size_t size, T* out) {
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size + 4));
  // A CDR little-endian encapsulation header, then the fuzzer's bytes.
  const std::uint8_t header[4] = {0, 1, 0, 0};
  std::memcpy(payload.data, header, 4);
  if (size) std::memcpy(payload.data + 4, data, size);
  payload.length = static_cast<std::uint32_t>(size + 4);
  PubSubType type;
  try {
    return type.deserialize(&payload, out);
  } catch (...) {
    return false;  // Fast CDR refuses it (NotEnoughMemoryException and the like)
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const int which = data[0] % 5;
  ++data;
  --size;
  std::string why;
  constexpr int kDrones = 8, kPoints = 51, kPeriod = 1;
  switch (which) {
    case 0: {
      // A planner process's trajectories (the world and the monitor take them so), each checked.
      msg::Trajectories b;
      if (Deserialize<msg::TrajectoriesPubSubType>(data, size, &b)) {
        std::vector<Vec3> p;
        for (const msg::Trajectory& m : b.items()) {
          RoundReport r;
          (void)FromTrajectory(m, kDrones, kPoints, &r, &p, &why);
        }
        // The commands made ahead that come with them (the world's take: without plan positions,
        // the prediction of the answer, when it is a plan's length).
        for (const msg::Command& m : b.commands()) {
          Commitment c;
          NextBegin next;
          std::string next_why;
          (void)FromCommand(m, kDrones, kPeriod, kPoints, false, &c, &why, kPoints, &next, &next_why, &p);
        }
      }
      break;
    }
    case 1: {
      msg::Commands b;
      if (Deserialize<msg::CommandsPubSubType>(data, size, &b)) {
        for (const msg::Command& m : b.items()) {
          Commitment c;
          (void)FromCommand(m, kDrones, kPeriod, kPoints, true, &c, &why);
          (void)FromCommand(m, kDrones, kPeriod, kPoints, false, &c, &why);
          NextBegin next;
          std::string next_why;
          (void)FromCommand(m, kDrones, kPeriod, kPoints, false, &c, &why, kPoints, &next, &next_why);
        }
      }
      break;
    }
    case 2: {
      msg::Negotiation m;
      if (Deserialize<msg::NegotiationPubSubType>(data, size, &m)) {
        NegotiationData d;
        // As a planner takes it: with a record of what it holds (one message: a reference refers
        // to what the same input held the first time through).
        HeldPredictions held;
        (void)FromNegotiation(m, kDrones, 2, 5, kPoints, &d, &why, 0, &held);
        if (FromNegotiation(m, kDrones, 2, 5, kPoints, &d, &why, 0, &held)) {
          // What a planner then reads: every opponent's prediction, every point.
          double sum = 0.0;
          for (const auto& [drone, opponents] : d.lists) {
            for (const OpponentView& o : opponents) {
              for (const Vec3& q : *o.p_world) sum += q.x();
            }
          }
          (void)sum;
        }
      }
      break;
    }
    case 3: {
      msg::Frame m;
      if (Deserialize<msg::FramePubSubType>(data, size, &m)) {
        FrameData f;
        (void)FromFrame(m, kDrones, kPoints, &f, &why);
      }
      break;
    }
    default: {
      msg::Progress m;
      if (Deserialize<msg::ProgressPubSubType>(data, size, &m)) {
        ProgressData p;
        (void)FromMsg(m, kDrones, &p, &why);
      }
      break;
    }
  }
  return 0;
}
