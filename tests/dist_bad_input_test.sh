#!/usr/bin/env bash
# Bad input for the distributed mode exits 2 with a message naming the key, before any process
# starts.
set -eu
bin=$1; src=$2
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
expect() {
  local want=$1; shift
  set +e; "$bin" run "$src/configs/headon.yaml" --out "$tmp/r" --replace "$@" > "$tmp/log" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] || { echo "FAIL: $* exited $rc, want 2"; cat "$tmp/log"; exit 1; }
  grep -q -- "$want" "$tmp/log" || { echo "FAIL: $* did not say '$want'"; cat "$tmp/log"; exit 1; }
  [ -z "$(ours "$tmp")" ] || { echo "FAIL: processes started"; exit 1; }
  echo "ok: $* -> exit 2: $(grep -m1 error "$tmp/log")"
}
expect "swarm.dds_profile" --set swarm.dds_profile=/nonexistent/profile.xml
printf '<dds><profiles><participant profile_name="other"><rtps><name>x</name></rtps></participant></profiles></dds>\n' > "$tmp/other.xml"
expect "swarm.dds_profile.*dronegame.participant" --set swarm.dds_profile="$tmp/other.xml"
# The two-host example with addresses this host does not have (TEST-NET-2): Fast DDS filtered
# them all out and made a participant that bound nothing, and the port check blamed "another
# process" for a port nobody held.
sed -e 's/10\.0\.0\.1/198.51.100.1/g' -e 's/10\.0\.0\.2/198.51.100.2/g' "$src/configs/dds/two-hosts.xml" > "$tmp/elsewhere.xml"
expect "none of its UDPv4 transport's interfaceWhiteList entries (198.51.100.1, 198.51.100.2) is the address of a running interface of this host" \
  --set swarm.dds_profile="$tmp/elsewhere.xml"
echo '<dds><profiles' > "$tmp/broken.xml"
expect "swarm.dds_profile.*cannot load" --set swarm.dds_profile="$tmp/broken.xml"
expect "swarm.rounds" --set swarm.rounds=some
expect "swarm.rounds" --set swarm.rounds=0
expect "swarm.drones_per_process" --set scenario.drones=200
expect "swarm.planner_timeout_s" --set swarm.planner_timeout_s=-1
expect "swarm.lost_fallback" --set swarm.lost_fallback=explode
expect "swarm.domain" --set swarm.domain=300
# Input the children read inside --out, which --replace empties first: the material given in an
# earlier run's directory was deleted, and the run failed on a missing ca.pem (exit 3). Refused,
# and the material and the earlier run left as they were.
mkdir -p "$tmp/r"; : > "$tmp/r/.dronegame.lock"  # (an earlier run's, for --replace)
bash "$src/dds/security/make-run-keys.sh" "$tmp/r/keys" 2 176 > /dev/null
expect "swarm.security_dir: $tmp/r/keys lies inside --out $tmp/r" --set swarm.security=on --set swarm.domain=176 \
  --set scenario.drones=2 --set swarm.security_dir="$tmp/r/keys"
[ -f "$tmp/r/keys/ca.pem" ] && [ -f "$tmp/r/keys/planner-0/key.pem" ] || { echo "FAIL: the given material was touched"; exit 1; }
cp "$(dirname "$bin")/../share/dronegame/dds/loopback.xml" "$tmp/r/profile.xml"
expect "swarm.dds_profile: $tmp/r/profile.xml lies inside --out $tmp/r" --set swarm.dds_profile="$tmp/r/profile.xml"
[ -f "$tmp/r/profile.xml" ] || { echo "FAIL: the profile was removed"; exit 1; }
rm -rf "$tmp/r"
# make-run-keys.sh takes the DOMAIN swarm.domain can name (0..200, as written: a governance for
# '041' was made, and the launcher then asked for swarm.domain 041, which it refuses) and names
# the certificates after DRONEGAME_RUN_ID when made by hand (docs/distributed.md, several hosts).
for d in 041 201; do
  if bash "$src/dds/security/make-run-keys.sh" "$tmp/k$d" 1 $d 2> "$tmp/keys.log"; then
    echo "FAIL: make-run-keys.sh took DOMAIN $d"; exit 1
  fi
  grep -q "DOMAIN must be a DDS domain 0..200" "$tmp/keys.log" || { echo "FAIL: DOMAIN $d: $(cat "$tmp/keys.log")"; exit 1; }
done
(umask 022 && DRONEGAME_RUN_ID=by-hand-7 bash "$src/dds/security/make-run-keys.sh" "$tmp/named/keys" 1 7 > /dev/null)
openssl x509 -in "$tmp/named/keys/world/cert.pem" -noout -subject | grep -q "dronegame-by-hand-7" ||
  { echo "FAIL: the certificates do not name DRONEGAME_RUN_ID"; exit 1; }
[ "$(stat -c %a "$tmp/named")" = 755 ] && [ "$(stat -c %a "$tmp/named/keys")" = 700 ] ||
  { echo "FAIL: modes $(stat -c %a "$tmp/named") / $(stat -c %a "$tmp/named/keys"), want 755 (the umask's) / 700"; exit 1; }
echo "ok: make-run-keys.sh: DOMAIN 041 and 201 refused; the run id from DRONEGAME_RUN_ID; DIR's parent as the umask makes it"

# A child binary started by hand (docs/distributed.md): its bad arguments exit 2 with the flag
# named, before any DDS entity exists; --help exits 0 with the usage.
child() {  # child "message" args...
  local want=$1; shift
  set +e; "$(dirname "$bin")/dronegame-world" "$@" > "$tmp/child.log" 2>&1; rc=$?; set -e
  [ "$rc" -eq 2 ] && grep -q -- "$want" "$tmp/child.log" || { echo "FAIL: dronegame-world $*: exit $rc"; cat "$tmp/child.log"; exit 1; }
  echo "ok: dronegame-world $* -> exit 2: $(head -1 "$tmp/child.log")"
}
profile="$(dirname "$bin")/../share/dronegame/dds/loopback.xml"
common=(--config "$src/configs/headon.yaml")
child "unknown option --bogus" --bogus x
child "unknown option --process" --process 1 "${common[@]}" --domain 9 --profile "$profile"
child "DDS domain 99999: its UDP ports would be above 65535" "${common[@]}" --domain 99999 --profile "$profile"
child "its UDP ports would be above 65535" "${common[@]}" --domain 9 --participant-id 99999 --profile "$profile"
child "--profile: /nonexistent.xml: no such file" "${common[@]}" --domain 9 --profile /nonexistent.xml
# A file that is no profile (a config given as the profile), as the launcher says of it (exit 3
# when the participant was made).
child "--profile: cannot load the DDS profile file $src/configs/headon.yaml" "${common[@]}" --domain 9 \
  --profile "$src/configs/headon.yaml"
child "--profile: cannot load the DDS profile file $tmp/broken.xml" "${common[@]}" --domain 9 --profile "$tmp/broken.xml"
child "interfaceWhiteList entries (198.51.100.1, 198.51.100.2) is the address of a running interface of this host" "${common[@]}" --domain 9 --profile "$tmp/elsewhere.xml"
# An empty number read as 0, and an option given twice took the last.
child "--domain: expected a whole number >= 0, got ''" "${common[@]}" --domain '' --profile "$profile"
child "--profile is given twice" "${common[@]}" --domain 9 --profile "$profile" --profile /nonexistent.xml
# The world writes no files: an --out given it was required, and ignored.
child "--out: only the monitor writes a run's files; this process takes no --out" "${common[@]}" --domain 9 \
  --profile "$profile" --out "$tmp/child_out"
"$(dirname "$bin")/dronegame-world" --help | grep -q "usage: --config FILE" || { echo "FAIL: dronegame-world --help"; exit 1; }
echo "ok: dronegame-world --help prints the usage, exit 0"

# The config's swarm.security and --security must agree (a process by hand without --security ran
# open under a config that says secured), and material made for another domain is named as such
# (Fast DDS said only that a topic had no access rule).
printf 'swarm:\n  security: on\n' > "$tmp/secured.yaml"
child "says swarm.security: on, but no --security DIR was given" --config "$tmp/secured.yaml" \
  --domain 9 --profile "$profile"
bash "$src/dds/security/make-run-keys.sh" "$tmp/keys" 1 177 > /dev/null
child "was given, but the config ($src/configs/headon.yaml) says swarm.security: off" "${common[@]}" --domain 177 \
  --profile "$profile" --security "$tmp/keys"
child "governance.p7s grants DDS domain 177, and this participant is on domain 178 (--domain)" \
  --config "$tmp/secured.yaml" --domain 178 --profile "$profile" --security "$tmp/keys"
[ -z "$(ours "$tmp")" ] || { echo "FAIL: a child was left"; exit 1; }
