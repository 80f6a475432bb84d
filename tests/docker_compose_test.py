"""docker/: no Docker engine runs on the CI machines, so check what can be checked here: the
compose file parses, names a world, a monitor and one planner per planner process of the config
it resolves, gives every process the same config, domain, profile and run identity, and its profile's initial
peers are the world's and the monitor's addresses; the Dockerfile builds with the scripts CI uses.
Run with /usr/bin/python3 (python3-yaml): docker_compose_test.py SOURCE_DIR"""
import os
import re
import sys
import xml.etree.ElementTree as ET

import yaml

src = sys.argv[1]
compose = yaml.safe_load(open(os.path.join(src, "docker/compose.yaml")))
services = compose["services"]
fail = []


def check(cond, what):
    if not cond:
        fail.append(what)


setup = " ".join(services["setup"]["command"])
drones = int(re.search(r"scenario\.drones=(\d+)", setup).group(1))
per = int(re.search(r"swarm\.drones_per_process=(\d+)", setup).group(1))
processes = (drones + per - 1) // per
planners = sorted(s for s in services if s.startswith("planner-"))
check(planners == sorted(f"planner-{p}" for p in range(processes)),
      f"planner services {planners} do not match {processes} planner processes")
check("world" in services and "monitor" in services, "world and monitor services")

profiles, domains, configs, run_ids = set(), set(), set(), set()
for name in ["world", "monitor"] + planners:
    cmd = services[name]["command"]
    binary = {"world": "dronegame-world", "monitor": "dronegame-monitor"}.get(name, "dronegame-planner")
    check(cmd[0] == binary, f"{name} runs {cmd[0]}, want {binary}")
    args = dict(zip(cmd[1::2], cmd[2::2]))
    profiles.add(args["--profile"])
    domains.add(args["--domain"])
    configs.add(args["--config"])
    if name.startswith("planner-"):
        check(args.get("--process") == name.split("-")[1], f"{name} has --process {args.get('--process')}")
    check(services[name]["depends_on"]["setup"]["condition"] == "service_completed_successfully",
          f"{name} does not wait for the config")
    run_ids.add(str(services[name].get("environment", {}).get("DRONEGAME_RUN_ID")))
check(len(profiles) == 1 and len(domains) == 1 and len(configs) == 1,
      "every process must share one profile, domain and config")
check(configs == {setup.split("> ")[-1].strip().rstrip('"')}, f"config {configs} is not what setup writes")
# (without it every member has the empty run identity: two runs on one network would mix)
check(len(run_ids) == 1 and "None" not in run_ids and "" not in run_ids,
      f"every process must have the same DRONEGAME_RUN_ID, got {run_ids}")

# The profile: where the image has it (/src is the repository), defining the participant profile
# with the world's and the monitor's addresses as initial peers.
profile = profiles.pop()
check(profile.startswith("/src/"), "profile must come from the image's /src")
path = os.path.join(src, profile[len("/src/"):])
check(os.path.isfile(path), f"{path} missing")
ns = {"d": "http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"}
root = ET.parse(path).getroot()
names = [p.get("profile_name") for p in root.iter("{%s}participant" % ns["d"])]
check(names == ["dronegame.participant"], f"participant profiles {names}")
peers = {a.text for a in root.iter("{%s}address" % ns["d"])}
addr = {n: services[n]["networks"]["dds"]["ipv4_address"] for n in ("world", "monitor")}
check(set(addr.values()) <= peers, f"initial peers {peers} do not include {addr}")
subnet = compose["networks"]["dds"]["ipam"]["config"][0]["subnet"]
check(all(a.startswith(subnet.rsplit(".", 1)[0] + ".") for a in addr.values()), "addresses outside the subnet")

# The Dockerfile builds with the CI's own script (which installs with install-deps.sh).
docker = open(os.path.join(src, "docker/Dockerfile")).read()
check(docker.startswith("# ") and "FROM debian:12" in docker, "Dockerfile must build on Debian 12")
check("bash scripts/build.sh" in docker, "Dockerfile must build with scripts/build.sh")
check("cmake --install build --prefix /opt/dronegame" in docker and "PATH=/opt/dronegame/bin" in docker,
      "the image must run the installed prefix")
check(os.path.isfile(os.path.join(src, "configs", "headon.yaml")), "setup's config is installed from configs/")
check("install-deps.sh" in open(os.path.join(src, "scripts/build.sh")).read(), "build.sh installs")
check(services["setup"]["build"]["dockerfile"] == "docker/Dockerfile", "setup builds docker/Dockerfile")
# Built, never pulled (Compose pulls a missing image first unless told otherwise), and the fixed
# addresses outside the range Docker gives the other containers.
check(services["setup"].get("pull_policy") == "build", "setup must have pull_policy: build")
ipam = compose["networks"]["dds"]["ipam"]["config"][0]
check("ip_range" in ipam, "the network must keep the fixed addresses out of its ip_range")
if "ip_range" in ipam:
    base, bits = ipam["ip_range"].split("/")
    first = int(base.rsplit(".", 1)[1])
    size = 2 ** (32 - int(bits))
    check(all(not (first <= int(a.rsplit(".", 1)[1]) < first + size) for a in addr.values()),
          f"fixed addresses {addr} inside ip_range {ipam['ip_range']}")
# A volume holding an earlier run is refused, not written over in place.
check("summary.json" in setup and "exit 2" in setup, "setup must refuse a volume holding an earlier run")

# Every shipped profile is well-formed XML (Fast DDS's parser lets "--" inside a comment pass;
# other tools, and the XML standard, do not).
for d in ("configs/dds", "docker"):
    for f in sorted(os.listdir(os.path.join(src, d))):
        if f.endswith(".xml"):
            try:
                ET.parse(os.path.join(src, d, f))
            except ET.ParseError as e:
                check(False, f"{d}/{f}: {e}")

if fail:
    print("FAIL:\n  " + "\n  ".join(fail))
    sys.exit(1)
print(f"ok: compose runs world, monitor and {len(planners)} planners with {path}")
