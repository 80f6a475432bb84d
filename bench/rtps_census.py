#!/usr/bin/env python3
"""A census of the RTPS traffic of one distributed run, from a packet capture of the loopback.

Usage: rtps_census.py CAPTURE.pcap RUN_DIR

CAPTURE.pcap: `tcpdump -i lo -s 0 -w CAPTURE.pcap udp` around the run (bench/startup_census.sh);
RUN_DIR: the run's directory, whose logs/processes.csv names each process by pid. Only the
standard library: it reads the classic pcap format of an Ethernet link (Linux's loopback) and
each datagram's RTPS header and submessage headers (RTPS 2.x, OMG formal/2019-04-03 section 9).

A process is known by its GUID prefix (Fast DDS puts the pid's low 16 bits in bytes 4-5 and the
participant id in bytes 8-11, little-endian) and a port by the participant id and the domain of
the standard port mapping (7400 + 250 d + 10 + 2 id for discovery, + 11 for user data), the
domain taken from the datagrams that name their destination (INFO_DST); a secured run's
participants take their prefixes from their certificates, so this census cannot name them.
Prints what the world
receives and sends on its discovery port, by submessage and built-in endpoint, and a timeline
per second; docs/performance.md ("The startup's heartbeat storm") says what it showed.
"""

import collections
import csv
import os
import struct
import sys

SUBMESSAGES = {0x01: "PAD", 0x06: "ACKNACK", 0x07: "HEARTBEAT", 0x08: "GAP", 0x09: "INFO_TS",
               0x0c: "INFO_SRC", 0x0e: "INFO_DST", 0x12: "NACK_FRAG", 0x13: "HEARTBEAT_FRAG",
               0x15: "DATA", 0x16: "DATA_FRAG",
               # eProsima's network statistics, appended to every datagram by a Fast DDS built
               # with FASTDDS_STATISTICS (Debian's is; RTPSStatisticsMessages.hpp, v2.9.1).
               0x80: "statistics (Fast DDS)"}
# Built-in writers (RTPS 2.x table 9.2); a reader's id is the writer's with 0xc7 for 0xc2.
BUILTIN = {0x000100c2: "SPDP", 0x000003c2: "SEDP publications", 0x000004c2: "SEDP subscriptions",
           0x000200c2: "participant message"}


def fail(message):
    sys.stderr.write("rtps_census: " + message + "\n")
    sys.exit(2)


def read_pcap(path):
    """Yields (time, destination port, RTPS message bytes) of each UDP datagram."""
    with open(path, "rb") as f:
        header = f.read(24)
        if len(header) < 24:
            fail(path + ": not a pcap file (too short)")
        magic = struct.unpack("<I", header[:4])[0]
        if magic in (0xa1b2c3d4, 0xa1b23c4d):
            order = "<"
        elif magic in (0xd4c3b2a1, 0x4d3cb2a1):
            order = ">"
        else:
            fail(path + ": not a classic pcap file (use tcpdump -w, not pcapng)")
        nano = magic in (0xa1b23c4d, 0x4d3cb2a1)
        if struct.unpack(order + "I", header[20:24])[0] != 1:
            fail(path + ": not an Ethernet capture (capture on lo)")
        while True:
            record = f.read(16)
            if len(record) < 16:
                return
            seconds, fraction, included, _ = struct.unpack(order + "IIII", record)
            packet = f.read(included)
            ip = packet[14:]
            if len(ip) < 28 or ip[0] >> 4 != 4 or ip[9] != 17:
                continue
            ihl = (ip[0] & 15) * 4
            dport = struct.unpack(">H", ip[ihl + 2:ihl + 4])[0]
            rtps = ip[ihl + 8:]
            if rtps[:4] == b"RTPS" and len(rtps) >= 20:
                yield seconds + fraction * (1e-9 if nano else 1e-6), dport, rtps


def submessages(rtps):
    """Yields (id, little-endian flag, body) of each submessage (bodies cut at the snap length)."""
    p = 20
    while p + 4 <= len(rtps):
        sid, flags = rtps[p], rtps[p + 1]
        little = bool(flags & 1)
        length = struct.unpack("<H" if little else ">H", rtps[p + 2:p + 4])[0]
        if length == 0 and sid not in (0x01, 0x09):
            # the last submessage may run to the end of the message (RTPS 2.x 9.4.5.1.3; a PAD's
            # or an INFO_TS's length 0 is a real length)
            yield sid, little, rtps[p + 4:]
            return
        yield sid, little, rtps[p + 4:p + 4 + length]
        p += 4 + length


def entity(body, at):
    return struct.unpack(">I", body[at:at + 4])[0] if len(body) >= at + 4 else None


def main():
    try:
        census()
    except struct.error as e:
        fail("a malformed datagram in the capture (%s): not an RTPS capture of the loopback?" % e)


def census():
    if len(sys.argv) != 3:
        fail("usage: rtps_census.py CAPTURE.pcap RUN_DIR")
    capture, run = sys.argv[1:]
    table = os.path.join(run, "logs", "processes.csv")
    if not os.path.isfile(capture):
        fail(capture + ": no such file")
    if not os.path.isfile(table):
        fail(table + ": no such file (RUN_DIR must be a distributed run's directory)")
    try:
        with open(table, newline="") as f:
            by_pid = {int(row["pid"]) & 0xffff: row["name"] for row in csv.DictReader(f)}
    except (KeyError, ValueError, TypeError) as e:
        fail("%s: not a run's process table (%s: %s)" % (table, type(e).__name__, e))

    def name_of(prefix):
        pid = struct.unpack("<H", prefix[4:6])[0]
        return by_pid.get(pid, "foreign " + prefix.hex())

    def participant_id(prefix):
        return struct.unpack("<I", prefix[8:12])[0]

    # First pass: the domain (from datagrams naming their destination) and who is who.
    domains = collections.Counter()
    messages = []
    for t, dport, rtps in read_pcap(capture):
        messages.append((t, dport, rtps))
        for sid, _, body in submessages(rtps):
            if sid == 0x0e and len(body) >= 12:
                offset = dport - 7410 - 2 * participant_id(body[:12])
                if offset >= 0 and offset % 250 in (0, 1):
                    domains[offset // 250] += 1
                break
    if not messages:
        fail(capture + ": no RTPS datagrams")
    if not domains:
        fail(capture + ": no datagram names its destination: cannot tell the domain")
    domain = domains.most_common(1)[0][0]
    names = {}
    for _, _, rtps in messages:
        prefix = rtps[8:20]
        name = name_of(prefix)
        base = 7410 + 250 * domain + 2 * participant_id(prefix)
        names[base] = (name, "discovery")
        names[base + 1] = (name, "user data")
    world_port = next((port for port, (name, kind) in names.items()
                       if name == "world" and kind == "discovery"), None)
    if world_port is None:
        fail("no datagram of the process named 'world' in %s: is %s the run that was captured?" % (table, run))

    def role(name):
        return "planners" if name.startswith("planner-") else name

    t0 = messages[0][0]
    received = collections.Counter()
    into_world = collections.Counter()
    acknacks = collections.Counter()
    world_sedp = collections.Counter()  # the world's SEDP publications writer: submessages
    world_datagrams = collections.Counter()  # ... and the datagrams holding them
    per_second = collections.defaultdict(collections.Counter)
    for t, dport, rtps in messages:
        sender = name_of(rtps[8:20])
        receiver, kind = names.get(dport, ("port %d" % dport, "?"))
        received[(role(receiver), kind)] += 1
        kinds = set()
        directed = False  # an INFO_DST naming a participant came before, in this datagram
        for sid, little, body in submessages(rtps):
            kind_name = SUBMESSAGES.get(sid, "0x%02x" % sid)
            if sid == 0x0e:
                directed = body[:12] != bytes(12)
            writer = entity(body, 8) if sid == 0x15 else entity(body, 4) if sid in (0x06, 0x07, 0x08) else None
            label = kind_name if writer is None else kind_name + " " + BUILTIN.get(writer, "user")
            if dport == world_port:
                into_world[label] += 1
                per_second[int(t - t0)][label] += 1
                if sid == 0x06 and writer == 0x000003c2 and len(body) >= 20:
                    bits = struct.unpack("<i" if little else ">i", body[16:20])[0]
                    acknacks["requesting samples" if bits > 0 else "acknowledging"] += 1
            if sender == "world" and writer == 0x000003c2 and sid in (0x07, 0x15):
                if sid == 0x15:
                    kind = "DATA"
                else:  # a built-in writer's readers share one entity id: INFO_DST tells them apart
                    kind = "HEARTBEAT to one reader" if directed else "HEARTBEAT to all readers"
                world_sedp[kind] += 1
                kinds.add(kind)
        for kind in kinds:
            world_datagrams[kind] += 1

    span = messages[-1][0] - t0
    print("capture: %d RTPS datagrams in %.1f s, DDS domain %d" % (len(messages), span, domain))
    print("\ndatagrams by receiver")
    for (who, kind), n in received.most_common():
        print("  %-24s %-10s %8d" % (who, kind, n))
    print("\nsubmessages into the world's discovery port")
    for label, n in into_world.most_common(12):
        print("  %-40s %8d" % (label, n))
    print("  of its SEDP publications ACKNACKs: %s" % ", ".join(
        "%d %s" % (n, k) for k, n in acknacks.most_common()))
    print("\nthe world's SEDP publications writer sent (a datagram per receiver; several submessages may share one)")
    print("  %-40s %8s %10s" % ("", "datagrams", "submessages"))
    for label, n in world_sedp.most_common():
        print("  %-40s %8d %10d" % (label, world_datagrams[label], n))
    print("\nper second into the world's discovery port (the five largest kinds)")
    for second in sorted(per_second):
        top = per_second[second].most_common(5)
        print("  %3d s: %s" % (second, ", ".join("%s %d" % kv for kv in top)))


if __name__ == "__main__":
    main()
