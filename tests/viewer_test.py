#!/usr/bin/python3
"""`dronegame view` in headless Chromium (Debian's chromium), with no network: the page is
self-contained (no external script or style), loads without errors, WebGL draws, the time slider
moves the drones to the recorded positions, and a screenshot shows drones of both groups.

usage: viewer_test.py DRONEGAME SOURCE_DIR
Chromium runs in a network namespace of its own (unshare --net: loopback only, so nothing can
leave the machine and nothing can be fetched); exits 77 (skipped) where one cannot be made.
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import matplotlib.image as mpimg
import numpy as np

CHROMIUM = "/usr/bin/chromium"


def fail(msg):
    print(f"FAIL: {msg}")
    sys.exit(1)


def chromium(url, profile, *extra):
    cmd = [CHROMIUM, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
           "--disable-dev-shm-usage", f"--user-data-dir={profile}", "--hide-scrollbars",
           "--window-size=1400,800", "--virtual-time-budget=8000", *extra, url]
    inner = "ip link set lo up && exec " + " ".join(f"'{c}'" for c in cmd)
    r = subprocess.run(["unshare", "--net", "sh", "-c", inner], capture_output=True, text=True, timeout=120)
    if r.returncode != 0:
        fail(f"chromium exited {r.returncode}: {r.stderr[-2000:]}")
    return r.stdout


def selftest(page, profile, what):
    """The page's #selftest result (viewer.js), after it ran without errors."""
    dom = chromium(f"file://{page}#selftest", profile, "--dump-dom")
    m = re.search(r'<pre id="selftest"[^>]*>(.*?)</pre>', dom, re.S)
    if not m or not m.group(1).strip():
        fail(f"{what}: the page did not run its self-test (script error before it?)")
    result = json.loads(m.group(1))
    print(f"self-test ({what}): {result}")
    if result["errors"]:
        fail(f"{what}: errors on the page: {result['errors']}")
    return result, dom


def main():
    exe, src = sys.argv[1], sys.argv[2]
    if not os.path.exists(CHROMIUM):
        fail(f"{CHROMIUM} not installed (scripts/install-deps.sh installs chromium)")
    if subprocess.run(["unshare", "--net", "true"], capture_output=True).returncode != 0:
        print("SKIP: cannot create a network namespace (needs root)")
        sys.exit(77)
    tmp = tempfile.mkdtemp()
    try:
        run = os.path.join(tmp, "run")
        subprocess.run([exe, "run", os.path.join(src, "configs/headon.yaml"), "--inprocess", "--out", run,
                        "--set", "scenario.drones=20", "--set", "sim.duration_s=20"],
                       check=True, capture_output=True)
        r = subprocess.run([exe, "view", run], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"dronegame view exited {r.returncode}: {r.stderr}")
        page = os.path.join(run, "view.html")
        html = open(page).read()
        external = re.findall(r'<(?:script|link|img)[^>]+(?:src|href)\s*=\s*"[^"]*"', html)
        if external:
            fail(f"the page loads external resources: {external[:3]}")
        print(f"ok: {page}: {len(html)} bytes, nothing external")

        result, dom = selftest(page, os.path.join(tmp, "p1"), "head-on")
        if not result["webgl"]:
            fail("no WebGL renderer")
        # (the starting camera left 10% of the head-on's positions, half of the crossing's, out)
        if result["in_view"] != 1:
            fail(f"the first view shows {100 * result['in_view']:.1f}% of the run's positions, not all")
        if "n/a (the game's bound is exact)" not in dom:
            fail("the game run's clipped row does not say the bound is exact (it said 'no solver')")
        if result["drones"] != 20 or result["frames"] != 200:
            fail(f"expected 20 drones over 200 frames, got {result['drones']} over {result['frames']}")
        if not (result["moved_m"] > 1.0 and result["matches_data"]):
            fail("the slider did not move drone 0 to its recorded position")
        # --every 1: the instants of whole seconds only (a long run's page), still a working replay.
        thin = os.path.join(tmp, "thin")
        shutil.copytree(run, thin)
        r = subprocess.run([exe, "view", thin, "--every", "1"], capture_output=True, text=True)
        if r.returncode != 0 or "20 instants of 20 drones" not in r.stdout + r.stderr:
            fail(f"dronegame view --every 1: exit {r.returncode}: {r.stdout} {r.stderr}")
        thin_result, _ = selftest(os.path.join(thin, "view.html"), os.path.join(tmp, "p1t"), "head-on")
        if thin_result["drones"] != 20 or thin_result["frames"] != 20 or not thin_result["matches_data"]:
            fail(f"view --every 1: expected 20 drones over 20 frames, got {thin_result['drones']} over "
                 f"{thin_result['frames']} (matches the data: {thin_result['matches_data']})")
        print("ok: view --every 1 keeps the 20 whole-second instants, and replays them")

        def drone_pixels(shot):
            img = mpimg.imread(shot)[:, :, :3]
            scene = img[:760, :1080]  # the 3-D view: left of the side panel, above the controls
            counts = {}
            for name, rgb in (("group 0 (blue)", (0x1f, 0x77, 0xb4)), ("group 1 (orange)", (0xff, 0x7f, 0x0e))):
                # Lambert shading darkens the colour: match its hue by the channel ratios.
                c = np.array(rgb, dtype=float) / 255.0
                norm = scene / np.maximum(scene.sum(axis=2, keepdims=True), 1e-6)
                close = np.abs(norm - c / c.sum()).sum(axis=2) < 0.08
                saturated = scene.max(axis=2) - scene.min(axis=2) > 0.25
                counts[name] = int((close & saturated).sum())
            return counts

        # Trails and plans hidden: the group colours in the scene can only come from the drones.
        shot = os.path.join(tmp, "view.png")
        chromium(f"file://{page}#t=10&trails=0&plans=0", os.path.join(tmp, "p2"), f"--screenshot={shot}")
        counts = drone_pixels(shot)
        print(f"screenshot {shot}: drone pixels {counts}")
        if min(counts.values()) < 30:
            fail(f"the screenshot does not show drones of both groups: {counts}")
        # The same page with the drones hidden: the check finds none (it can fail).
        empty = os.path.join(tmp, "empty.png")
        chromium(f"file://{page}#t=10&trails=0&plans=0&drones=0", os.path.join(tmp, "p3"), f"--screenshot={empty}")
        none = drone_pixels(empty)
        if max(none.values()) >= 30:
            fail(f"the drone-pixel check finds drones where none are drawn: {none}")
        print(f"control without drones: {none}")
        keep = os.environ.get("DRONEGAME_KEEP_SCREENSHOT")
        if keep:
            shutil.copy(shot, keep)
        # A run with drones lost and losses of separation: the page lists them, greys the lost
        # drones from their loss on, joins a pair while it is too close, and a seek while
        # playing stays where it went.
        lossy = os.path.join(tmp, "lossy")
        subprocess.run([exe, "run", os.path.join(src, "configs/crossing.yaml"), "--inprocess", "--out", lossy,
                        "--set", "scenario.drones=20", "--set", "sim.duration_s=15", "--set", "comm.loss=0.2",
                        "--set", "comm.delay_s=0.3", "--set", "comm.crash=3@2,5@2.5", "--set", "monitor.separation_m=0.5"],
                       check=True, capture_output=True)
        r = subprocess.run([exe, "view", lossy], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"dronegame view exited {r.returncode}: {r.stderr}")
        res, dom = selftest(os.path.join(lossy, "view.html"), os.path.join(tmp, "p4"), "lost drones, events")
        if res["in_view"] != 1:
            fail(f"the crossing's first view shows {100 * res['in_view']:.1f}% of its positions, not all")
        if not (res["events"] > 0 and res["events_listed"] == min(res["events"], 500)):
            fail(f"the events are not listed: {res['events_listed']} of {res['events']}")
        if not (res.get("lost_grey_at_end") and res.get("lost_coloured_at_start")):
            fail("a lost drone is not grey from its loss on (and coloured before)")
        if not res.get("pair_segments", 0) >= 1:
            fail("no pair joined at an event's closest approach")
        if res["seek_while_playing"] != res["seek_target"]:
            fail(f"a seek while playing was undone: frame {res['seek_while_playing']}, sought {res['seek_target']}")
        for word in ("drone 3 at 2", "drone 5 at 2.5", "planner"):
            if word not in dom:
                fail(f"the lossy run's page does not say {word!r}")
        bad = subprocess.run([exe, "view", os.path.join(tmp, "nothing-here")], capture_output=True, text=True)
        if bad.returncode != 2 or "no such directory" not in bad.stderr:
            fail(f"view of a missing directory: exit {bad.returncode}, {bad.stderr!r}")
        print("ok: loads without errors, the slider moves the drones, the screenshot shows both groups")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
