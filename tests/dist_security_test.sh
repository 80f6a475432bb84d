#!/usr/bin/env bash
# swarm.security: on (DDS Security: a run-local CA, per-participant identities and permissions,
# signed governance, encrypted traffic; docs/distributed.md):
#  1. a secured run writes the in-process run's files byte for byte, its key files private while
#     it runs and removed after it (kept with swarm.keep_keys);
#  2. participants without the run's certificates learn nothing and deliver nothing: a Cyclone
#     DDS reader of every topic from before the start reads no sample, and a Fast DDS participant
#     publishing on every topic mid-run (tests/rogue_participant.cc) has none of its samples
#     delivered (the run's drop counters stay 0, where an open run drops and counts them);
#  3. tampered material is refused with a clear message: by the launcher before anything starts
#     (exit 2), and by a process started by hand on it (exit 3); so is material signed by the
#     run's CA that Fast DDS would still not take (a grant for another domain, a SHA-384
#     certificate), and keep_keys with material made beforehand;
#  4. the material script's settings and openssl's version are checked before --out is claimed.
set -eu
bin=$1; src=$2; peer=$3; rogue=$4
. "$src/tests/dist_lib.sh"
tmp=$(mktemp -d); trap 'cleanup_with_peers "$tmp"' EXIT
shm_list > "$tmp/shm.before"
cfg=$src/configs/headon.yaml
# Long enough (several seconds) for an intruder to join well before the end; 3 planner processes.
# (480 s: 240 s took about 3-4 s once the control topics were best effort.)
set_args=(--set scenario.drones=6 --set sim.duration_s=480 --set swarm.drones_per_process=2)
"$bin" run "$cfg" --inprocess --out "$tmp/ref" "${set_args[@]}" > "$tmp/ref.log" 2>&1
same_as_ref() { same_run_files "$tmp/ref" "$1"; }
domain=$(free_domain 60 79)

# 1 and 2: a secured run with a Cyclone reader from the start and a Fast DDS intruder mid-run.
"$peer" read --domain "$domain" --seconds 300 --out "$tmp/intruder.txt" > "$tmp/reader.log" 2>&1 &
peers+=($!); reader=$!
wait_peer_ready "$tmp/reader.log"
"$bin" run "$cfg" --out "$tmp/sec" "${set_args[@]}" --set swarm.domain="$domain" --set swarm.security=on \
  > "$tmp/sec.log" 2>&1 &
run_pid=$!
wait_lines "$tmp/sec/trajectories.csv" 13 60
[ "$(stat -c %a "$tmp/sec/security")" = 700 ] || { echo "FAIL: the material's directory is not private"; exit 1; }
modes=$(find "$tmp/sec/security" -name key.pem -printf '%m\n' | sort -u)
[ "$modes" = 600 ] || { echo "FAIL: key modes '$modes', want 600"; ls -laR "$tmp/sec/security"; exit 1; }
[ "$(find "$tmp/sec/security" -name key.pem | wc -l)" -eq 6 ] || { echo "FAIL: not 6 keys"; exit 1; }
# The reader leaves before the writer joins: a Fast DDS writer without positive acknowledgements
# (the rogue used our QoS when the control topics were reliable) matched with a Cyclone reader
# tripped an assertion inside Fast DDS 2.9 (StatefulWriter.cpp:446), which is the intruders'
# business, not the run's.
kill -TERM "$reader"; wait "$reader" || true
"$rogue" "$domain" "$src/configs/dds/loopback.xml" 60 6 51 1 > "$tmp/rogue.log" 2>&1 &
rogue_pid=$!
peers+=("$rogue_pid")
wait_peer_ready "$tmp/rogue.log"
still_running_with_peer "$run_pid" "$tmp/sec/trajectories.csv" 60  # 10 control steps
rc=0; wait "$run_pid" || rc=$?
kill -TERM "$rogue_pid" 2>/dev/null || true  # it writes until the run is over
wait "$rogue_pid" || true
[ "$rc" -eq 0 ] || { echo "FAIL: the secured run exited $rc"; cat "$tmp/sec.log"; tail -n 5 "$tmp/sec/logs/"*; exit 1; }
grep -q "DDS Security, made in [0-9.]* s: .*/security: CA, 6 identities and permissions, governance (run .*; protection: data ENCRYPT" "$tmp/sec.log" || { echo "FAIL: the launcher did not say it secured the run"; cat "$tmp/sec.log"; exit 1; }
same_as_ref "$tmp/sec"
# The world made its endpoints once every member was authenticated (a Cyclone reader on the
# domain counts for nothing), not at its wait's bound.
grep -q "^world: all [0-9]* members discovered after" "$tmp/sec/logs/world.log" ||
  { echo "FAIL: the secured world did not see every member authenticated"; cat "$tmp/sec/logs/world.log"; exit 1; }
[ -z "$(find "$tmp/sec/security" -name '*key*')" ] || { echo "FAIL: private keys left after the run"; exit 1; }
[ -f "$tmp/sec/security/world/cert.pem" ] || { echo "FAIL: the certificates were removed too"; exit 1; }
grep -q "private keys are removed when the run ends" "$tmp/sec.log" &&
  grep -q "^dronegame: the run is over: 6 private keys removed from $tmp/sec/security" "$tmp/sec/logs/security.log" ||
  { echo "FAIL: the removal of the keys is not said"; cat "$tmp/sec/logs/security.log"; exit 1; }
cat "$tmp/rogue.log"
grep -q "rogue: [1-9][0-9]* samples sent" "$tmp/rogue.log" || { echo "FAIL: the intruder sent nothing"; exit 1; }
for k in samples_dropped_by_world samples_dropped_by_monitor; do
  [ "$(json_number "$tmp/sec/summary.json" $k)" = 0 ] || { echo "FAIL: $k: an intruder's sample was delivered"; exit 1; }
done
total=$(awk '$1 == "total" { print $5 }' "$tmp/intruder.txt")
[ "$total" = 0 ] || { echo "FAIL: the intruding reader read $total samples"; cat "$tmp/intruder.txt"; exit 1; }
echo "ok 1, 2: secured run identical to in-process; intruders: reader 0 samples, writer 0 delivered; keys removed"

# swarm.keep_keys keeps them. (A DRONEGAME_KEYS_RUN_ID in the user's environment does not name
# the run's certificates: the launcher's run identity does; the user's had won.)
DRONEGAME_KEYS_RUN_ID=users-own "$bin" run "$cfg" --out "$tmp/kept" --set scenario.drones=2 --set sim.duration_s=2 \
  --set swarm.security=on --set swarm.keep_keys=true > "$tmp/kept.log" 2>&1 ||
  { echo "FAIL: keep_keys run"; cat "$tmp/kept.log"; exit 1; }
[ "$(find "$tmp/kept/security" -name key.pem | wc -l)" -eq 5 ] || { echo "FAIL: swarm.keep_keys did not keep the keys"; exit 1; }
grep -q "the private keys are kept after the run (swarm.keep_keys)" "$tmp/kept.log" &&
  ! grep -q "private keys removed" "$tmp/kept/logs/security.log" || { echo "FAIL: kept keys said wrongly"; exit 1; }
subject=$(openssl x509 -in "$tmp/kept/security/world/cert.pem" -noout -subject)
case $subject in *users-own*) echo "FAIL: the certificates named the user's DRONEGAME_KEYS_RUN_ID: $subject"; exit 1 ;; esac

# 3. Tampered material: made beforehand (as for several hosts), one byte of a permissions file changed.
bash "$src/dds/security/make-run-keys.sh" "$tmp/keys" 3 "$domain" > /dev/null
p7s=$tmp/keys/monitor/permissions.p7s
line=$(grep -n "<subscribe>" "$p7s" | head -1 | cut -d: -f1)
sed -i "${line}s/<subscribe>/<subscribe >/" "$p7s"
rc=0
"$bin" run "$cfg" --out "$tmp/tampered" "${set_args[@]}" --set swarm.domain="$domain" --set swarm.security=on \
  --set swarm.security_dir="$tmp/keys" > "$tmp/tampered.log" 2>&1 || rc=$?
cat "$tmp/tampered.log"
[ "$rc" -eq 2 ] || { echo "FAIL: tampered permissions: exit $rc, want 2"; exit 1; }
grep -q "monitor/permissions.p7s: its signature does not check against" "$tmp/tampered.log" ||
  { echo "FAIL: the message does not name the tampered file"; exit 1; }
[ ! -e "$tmp/tampered/logs" ] || { echo "FAIL: a process started with tampered material"; exit 1; }
# A process started by hand on it fails at once, saying which files to check.
"$bin" check "$cfg" --set scenario.drones=6 --set swarm.drones_per_process=2 --set swarm.security=on > "$tmp/cfg.yaml"
rc=0
timeout 30 "$(dirname "$bin")/dronegame-monitor" --config "$tmp/cfg.yaml" --domain "$domain" \
  --profile "$src/configs/dds/loopback.xml" --out "$tmp/byhand" --security "$tmp/keys" > "$tmp/byhand.log" 2>&1 || rc=$?
cat "$tmp/byhand.log"
[ "$rc" -eq 3 ] || { echo "FAIL: the monitor on tampered material exited $rc, want 3"; exit 1; }
grep -q "with DDS Security: .* is missing or refused (check: openssl verify .*; openssl smime -verify" "$tmp/byhand.log" ||
  { echo "FAIL: no clear message from the monitor"; exit 1; }
# The same material untampered runs (several hosts would share it like this). (Its CA key kept
# for the re-signed documents below; the launcher's check does not mind it.)
rm -rf "$tmp/keys"
DRONEGAME_KEEP_CA_KEY=1 bash "$src/dds/security/make-run-keys.sh" "$tmp/keys" 3 "$domain" > /dev/null
"$bin" run "$cfg" --out "$tmp/given" --set scenario.drones=6 --set sim.duration_s=20 --set swarm.drones_per_process=2 \
  --set swarm.domain="$domain" --set swarm.security=on --set swarm.security_dir="$tmp/keys" > "$tmp/given.log" 2>&1 ||
  { echo "FAIL: a run on material made beforehand"; cat "$tmp/given.log"; exit 1; }
[ "$(find "$tmp/keys" -name key.pem | wc -l)" -eq 6 ] || { echo "FAIL: the launcher removed keys it did not make"; exit 1; }
grep -q "DDS Security: the material given in $tmp/keys (its CA, governance for DDS domain $domain, 6 identities" "$tmp/given.log" ||
  { echo "FAIL: the launcher did not say the run is secured with the material given"; cat "$tmp/given.log"; exit 1; }
grep -q "world: DDS Security on, material in $tmp/keys" "$tmp/given/logs/world.log" ||
  { echo "FAIL: the world's log does not say it is secured"; exit 1; }
# Material whose files are each sound but do not belong together is refused before anything
# starts too (Fast DDS refused it only in a child, exit 3, or never matched): a key of another
# participant, two participants' directories swapped, another participant's permissions.
refused() {  # refused WANT [ARG...]: a run on $tmp/keys (with ARG) exits 2 saying WANT, nothing started
  local rc=0 want=$1
  shift
  rm -rf "$tmp/mixed"
  "$bin" run "$cfg" --out "$tmp/mixed" --set scenario.drones=6 --set sim.duration_s=2 --set swarm.drones_per_process=2 \
    --set swarm.domain="$domain" --set swarm.security=on --set swarm.security_dir="$tmp/keys" "$@" > "$tmp/mixed.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "$want" "$tmp/mixed.log" && [ ! -e "$tmp/mixed/logs" ] ||
    { echo "FAIL: mixed material ($want): exit $rc"; cat "$tmp/mixed.log"; exit 1; }
}
cp "$tmp/keys/world/key.pem" "$tmp/world.key"
cp "$tmp/keys/monitor/key.pem" "$tmp/keys/world/key.pem"
refused "world/key.pem: not the key of"
cp "$tmp/world.key" "$tmp/keys/world/key.pem"
mv "$tmp/keys/planner-0" "$tmp/keys/p0"; mv "$tmp/keys/planner-1" "$tmp/keys/planner-0"; mv "$tmp/keys/p0" "$tmp/keys/planner-1"
refused "planner-0/cert.pem: the certificate of 'CN=planner-1"
mv "$tmp/keys/planner-0" "$tmp/keys/p0"; mv "$tmp/keys/planner-1" "$tmp/keys/planner-0"; mv "$tmp/keys/p0" "$tmp/keys/planner-1"
cp "$tmp/keys/world/permissions.p7s" "$tmp/world.p7s"
cp "$tmp/keys/monitor/permissions.p7s" "$tmp/keys/world/permissions.p7s"
refused "world/permissions.p7s: grants 'CN=monitor"
cp "$tmp/world.p7s" "$tmp/keys/world/permissions.p7s"
# Signed by the run's CA and still not what Fast DDS takes (a probe: the first stalled the run
# until swarm.startup_timeout_s, the second failed in the child, exit 3): a grant for another
# domain, and a certificate signed ecdsa-with-SHA384.
cp "$tmp/keys/planner-0/permissions.p7s" "$tmp/p0.p7s"
sed "s|<domains><id>$domain</id></domains>|<domains><id>$((domain + 1))</id></domains>|" \
  "$tmp/keys/planner-0/permissions.xml" > "$tmp/p0.xml"
! cmp -s "$tmp/p0.xml" "$tmp/keys/planner-0/permissions.xml" || { echo "FAIL: the test's grant edit changed nothing"; exit 1; }
openssl smime -sign -text -md sha256 -signer "$tmp/keys/ca.pem" -inkey "$tmp/keys/ca.key" -in "$tmp/p0.xml" \
  -out "$tmp/keys/planner-0/permissions.p7s"
refused "planner-0/permissions.p7s: its grant's allow rules name no DDS domain $domain (swarm.domain)"
cp "$tmp/p0.p7s" "$tmp/keys/planner-0/permissions.p7s"
cp "$tmp/keys/planner-1/cert.pem" "$tmp/p1.pem"
org=$(openssl x509 -in "$tmp/p1.pem" -noout -subject -nameopt RFC2253 | sed 's/.*,O=//')
openssl req -new -key "$tmp/keys/planner-1/key.pem" -subj "/O=$org/CN=planner-1" 2>/dev/null |
  openssl x509 -req -CA "$tmp/keys/ca.pem" -CAkey "$tmp/keys/ca.key" -sha384 -days 30 \
    -out "$tmp/keys/planner-1/cert.pem" 2>/dev/null
refused "planner-1/cert.pem: signed ecdsa-with-SHA384, which Fast DDS 2.9 does not accept"
cp "$tmp/p1.pem" "$tmp/keys/planner-1/cert.pem"
# keep_keys does nothing for material made beforehand: refused.
refused "swarm.keep_keys: the keys of swarm.security_dir are never removed" --set swarm.keep_keys=true
echo "ok 3: tampered permissions refused (exit 2 before any process, exit 3 by hand); given material runs; mixed material, a grant for another domain, a SHA-384 certificate refused"

# 4. The material script's settings and openssl are checked before --out is claimed: a bad
# setting or an openssl older than 3.0 (1.1.1 has no -noenc) is bad input, exit 2, nothing made.
launcher_refuses() {  # launcher_refuses WANT ENV...: a secured run with ENV exits 2 saying WANT, --out untouched
  local want=$1 rc=0
  shift
  rm -rf "$tmp/nokeys"
  env "$@" "$bin" run "$cfg" --out "$tmp/nokeys" --set scenario.drones=2 --set sim.duration_s=1 --set swarm.security=on \
    > "$tmp/nokeys.log" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "$want" "$tmp/nokeys.log" && [ ! -e "$tmp/nokeys" ] ||
    { echo "FAIL: $* ($want): exit $rc"; cat "$tmp/nokeys.log"; ls -la "$tmp/nokeys" 2>&1; exit 1; }
}
launcher_refuses "swarm.security: DRONEGAME_VALID_DAYS must be a whole number of days >= 1" DRONEGAME_VALID_DAYS=0
launcher_refuses "swarm.security: DRONEGAME_KEY_JOBS must be a whole number >= 1" DRONEGAME_KEY_JOBS=x
mkdir -p "$tmp/oldssl"
printf '#!/bin/sh\necho "OpenSSL 1.1.1w  11 Sep 2023"\n' > "$tmp/oldssl/openssl"
chmod +x "$tmp/oldssl/openssl"
launcher_refuses "swarm.security: DDS Security material needs OpenSSL 3.0 or later .* says: OpenSSL 1.1.1w" \
  PATH="$tmp/oldssl:$PATH"
echo "ok 4: the material script's settings and openssl checked before anything is claimed"
assert_clean "$tmp" "$tmp/shm.before"
