#!/usr/bin/env bash
# make-run-keys.sh DIR P DOMAIN  (installed as share/dronegame/security/make-run-keys.sh)
# make-run-keys.sh --check        only check the environment below and openssl (>= 3.0); exit 2
#                                 with a message if either would fail (the launcher runs it
#                                 before it claims the run directory)
#
# DDS Security material of one dronegame run (`swarm.security: on`, docs/distributed.md), for
# Fast DDS 2.9's built-in plugins (builtin.PKI-DH, builtin.Access-Permissions,
# builtin.AES-GCM-GMAC). Participants: world, monitor, launcher, planner-0 .. planner-(P-1).
# DIR must not exist or be empty. The launcher runs it for each secured run (into RUN/security);
# run it yourself to share one run's material between hosts.
#
#   DIR/                              0700 (umask 077: files 0600, directories 0700)
#     ca.pem                          run-local CA (ECDSA prime256v1, SHA-256), identity CA
#                                     and permissions CA; its key is deleted at the end
#     governance.xml governance.p7s   the domain rule for DOMAIN, S/MIME-signed by the CA
#     <name>/key.pem                  ECDSA prime256v1 private key, unencrypted (0600)
#     <name>/cert.pem                 subject CN=<name>,O=dronegame-<RUN_ID>, signed by the CA
#     <name>/permissions.xml .p7s     that participant's grant (default DENY), signed by the CA
#
# Environment (all optional):
#   DRONEGAME_KEYS_RUN_ID          goes into O=dronegame-<RUN_ID> (default: DRONEGAME_RUN_ID, else UTC
#                                  time + pid); [A-Za-z0-9._-]
#   DRONEGAME_VALID_DAYS           certificates and grants (default 30)
#   DRONEGAME_KEY_JOBS                 parallel openssl processes (default: nproc)
#   DRONEGAME_KEEP_CA_KEY=1          keep DIR/ca.key (default: deleted, nobody can mint identities later)
#   DRONEGAME_RTPS_PROTECTION        rtps_protection_kind (default NONE: the payloads are encrypted, the
#                          RTPS headers, heartbeats and acknowledgements not; ENCRYPT wraps them
#                          all, discovery included: 1.6-1.9x the run time of an open run
#                          in bench/security_cost.sh, docs/distributed.md)
#   DRONEGAME_DISCOVERY_PROTECTION   discovery_protection_kind (default NONE; not NONE also sets the
#                          topics' enable_discovery_protection)
#   DRONEGAME_LIVELINESS_PROTECTION  liveliness_protection_kind (default NONE; likewise)
#   DRONEGAME_METADATA_PROTECTION    the topics' metadata_protection_kind (default NONE: the
#                          submessages around a payload (heartbeats, gaps) are not authenticated,
#                          so a host on the network could forge a gap that makes a reader skip a
#                          control sample; SIGN closes that, at a cost not measured yet)
#   DRONEGAME_DATA_PROTECTION        the topics' data_protection_kind (default ENCRYPT)
#
# Fast DDS 2.9.1 facts this relies on (from its sources, and tested on Debian 12):
#   * certificates must be signed ecdsa-with-SHA256 (or sha256/sha1WithRSAEncryption); e.g.
#     ecdsa-with-SHA384 fails validate_local_identity with an empty error message;
#   * governance/permissions are read with SMIME_read_PKCS7 + PKCS7_verify(PKCS7_TEXT): sign
#     with `openssl smime -sign -text` (or `openssl cms -sign -text`), signer certificate
#     embedded; without -text the participant cannot be created;
#   * the XML is parsed strictly in the element order of the OMG XSD;
#   * topic expressions are fnmatch(pattern, topic, FNM_NOESCAPE): no FNM_PATHNAME, so '*'
#     matches '/' too ("dronegame/*" covers "dronegame/negotiation/7"); a topic no governance
#     rule covers cannot have writers or readers at all;
#   * a grant's subject_name is compared, component by component split at ',', with the
#     RFC 2253 form of the certificate subject, i.e. in reverse -subj order; no escaping is
#     understood: keep , + " \ < > ; = out of names;
#   * validity is read with std::mktime (local time) from %Y-%m-%dT%H:%M:%S: the grants'
#     times are written in local time, not_before two days back and not_after two days beyond
#     the certificates' end, so that no pair of time zones (at most 26 h apart) puts the first in
#     the future on another host or ends a grant before its certificate (the certificates, in
#     UTC, bound the validity);
#   * each participant sends its whole permissions document in every authentication
#     handshake, in one RTPS message of at most 65500 bytes: a document above ~62 KB makes
#     every handshake fail ("Cannot serialize ParticipantGenericMessage"); one document with
#     all grants passes that at P ~ 72, hence one document per participant.
set -euo pipefail

CHECK_ONLY=0
if [ $# -eq 1 ] && [ "$1" = --check ]; then
  CHECK_ONLY=1
elif [ $# -ne 3 ]; then
  echo "usage: $0 DIR P DOMAIN, or $0 --check" >&2
  exit 2
else
  DIR=$1 P=$2 DOMAIN=$3
  # (decimal, no leading 0: the governance's <id> is compared with swarm.domain as written, and
  # swarm.domain takes a DDS domain of 0..200)
  case $P in '' | *[!0-9]* | 0*) echo "P (planner processes) must be a whole number >= 1 (no leading 0), got '$P'" >&2; exit 2 ;; esac
  case $DOMAIN in '' | *[!0-9]* | 0?*) echo "DOMAIN must be a DDS domain 0..200 (decimal, no leading 0), got '$DOMAIN'" >&2; exit 2 ;; esac
  [ "${#DOMAIN}" -le 3 ] && [ "$DOMAIN" -le 200 ] || { echo "DOMAIN must be a DDS domain 0..200, got $DOMAIN" >&2; exit 2; }
fi
# OpenSSL 3.0 or later: req -CA and -noenc (1.1.1 says "Unrecognized flag noenc").
OPENSSL_VERSION=$(openssl version 2>/dev/null) || OPENSSL_VERSION=
case $OPENSSL_VERSION in
  "OpenSSL "[3-9].* | "OpenSSL "[1-9][0-9].*) ;;
  *) echo "DDS Security material needs OpenSSL 3.0 or later (openssl req -CA, -noenc); 'openssl version' says:" \
       "${OPENSSL_VERSION:-nothing (is openssl installed? Debian: apt-get install openssl)}" >&2
     exit 2 ;;
esac
# (by hand, the run's DRONEGAME_RUN_ID, as docs/distributed.md's several hosts export it; the
# launcher passes DRONEGAME_KEYS_RUN_ID)
RUN_ID=${DRONEGAME_KEYS_RUN_ID:-${DRONEGAME_RUN_ID:-$(date -u +%Y%m%dT%H%M%SZ)-$$}}
case $RUN_ID in *[!A-Za-z0-9._-]*)
  echo "the run id ('$RUN_ID', from DRONEGAME_KEYS_RUN_ID or DRONEGAME_RUN_ID) may contain only [A-Za-z0-9._-]" >&2
  exit 2 ;; esac
VALID_DAYS=${DRONEGAME_VALID_DAYS:-30}
case $VALID_DAYS in '' | *[!0-9]* | 0*) echo "DRONEGAME_VALID_DAYS must be a whole number of days >= 1 (no leading 0), got '$VALID_DAYS'" >&2; exit 2 ;; esac
[ "$VALID_DAYS" -le 36500 ] || { echo "DRONEGAME_VALID_DAYS must be at most 36500, got $VALID_DAYS" >&2; exit 2; }
JOBS=${DRONEGAME_KEY_JOBS:-$(nproc)}
ORG="dronegame-$RUN_ID"
RTPS=${DRONEGAME_RTPS_PROTECTION:-NONE}
DISC=${DRONEGAME_DISCOVERY_PROTECTION:-NONE}
LIVE=${DRONEGAME_LIVELINESS_PROTECTION:-NONE}
META=${DRONEGAME_METADATA_PROTECTION:-NONE}
DATA=${DRONEGAME_DATA_PROTECTION:-ENCRYPT}
for k in "$RTPS" "$DISC" "$LIVE" "$META" "$DATA"; do
  case $k in NONE | SIGN | ENCRYPT | SIGN_WITH_ORIGIN_AUTHENTICATION | ENCRYPT_WITH_ORIGIN_AUTHENTICATION) ;;
    *) echo "bad protection kind $k" >&2; exit 2 ;; esac
done
[ "$DISC" = NONE ] && TDISC=false || TDISC=true
[ "$LIVE" = NONE ] && TLIVE=false || TLIVE=true
[ "$JOBS" -ge 1 ] 2>/dev/null || { echo "DRONEGAME_KEY_JOBS must be a whole number >= 1, got '$JOBS'" >&2; exit 2; }
[ "$CHECK_ONLY" = 0 ] || exit 0

user_umask=$(umask)
umask 077
# The directory is this user's own: made here with mode 0700 (mkdir without -p fails if someone
# made it in the meantime), or, made beforehand, a real directory this user owns that no one
# else may write to. (With a permissive umask another user could otherwise make it first, own
# it, and swap the material.)
if [ -e "$DIR" ] || [ -L "$DIR" ]; then
  if [ -L "$DIR" ] || [ ! -d "$DIR" ] || [ ! -O "$DIR" ]; then
    echo "$DIR exists and is not a directory of this user's own (made by someone else?)" >&2
    exit 2
  fi
  case $(stat -c %A "$DIR") in
    ?????w???? | ????????w?) echo "$DIR may be written by others (chmod 700 it)" >&2; exit 2 ;;
  esac
else
  (umask "$user_umask" && mkdir -p "$(dirname "$DIR")")  # (its parents as the user's umask makes them)
  mkdir -m 0700 "$DIR"
fi
if [ -n "$(ls -A "$DIR")" ]; then
  echo "$DIR is not empty" >&2
  exit 2
fi
chmod 0700 "$DIR"
cd "$DIR"
trap 'rm -f openssl.cnf req.err' EXIT  # (also when a step fails)

# Our own openssl configuration: the system one's [req] section would make every
# certificate a CA. The CA has digitalSignature too: it signs the S/MIME documents, and
# PKCS7_verify checks the signer's S/MIME signing purpose.
cat > openssl.cnf <<'EOF'
[req]
distinguished_name = dn
prompt = no
[dn]
[ca_ext]
basicConstraints = critical, CA:TRUE
keyUsage = critical, keyCertSign, cRLSign, digitalSignature
subjectKeyIdentifier = hash
[id_ext]
basicConstraints = critical, CA:FALSE
keyUsage = critical, digitalSignature, keyAgreement
subjectKeyIdentifier = hash
authorityKeyIdentifier = keyid
EOF
export OPENSSL_CONF="$PWD/openssl.cnf"

# (openssl req writes its key generation's progress on stderr: kept, and shown only if it fails)
openssl req -x509 -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -noenc \
  -keyout ca.key -out ca.pem -sha256 -days "$VALID_DAYS" -extensions ca_ext \
  -subj "/O=$ORG/CN=dronegame run CA" 2>req.err || { cat req.err >&2; rm -f req.err; exit 1; }
rm -f req.err

names=(world monitor launcher)
for ((p = 0; p < P; p++)); do names+=("planner-$p"); done

# Governance: one domain rule; one topic rule for every dronegame topic.
cat > governance.xml <<EOF
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id>$DOMAIN</id></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>$DISC</discovery_protection_kind>
      <liveliness_protection_kind>$LIVE</liveliness_protection_kind>
      <rtps_protection_kind>$RTPS</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>dronegame/*</topic_expression>
          <enable_discovery_protection>$TDISC</enable_discovery_protection>
          <enable_liveliness_protection>$TLIVE</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>$META</metadata_protection_kind>
          <data_protection_kind>$DATA</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
EOF

# Permissions.
not_before=$(date -d '-2 days' +%Y-%m-%dT%H:%M:%S)
not_after=$(date -d "+$((VALID_DAYS + 2)) days" +%Y-%m-%dT%H:%M:%S)

topics() {  # topics KIND TOPIC... : a <publish> or <subscribe> element
  local kind=$1
  shift
  printf '        <%s>\n          <topics>\n' "$kind"
  printf '            <topic>%s</topic>\n' "$@"
  printf '          </topics>\n        </%s>\n' "$kind"
}

grant() {  # grant NAME
  local n=$1
  printf '    <grant name="%s">\n' "$n"
  printf '      <subject_name>CN=%s,O=%s</subject_name>\n' "$n" "$ORG"
  printf '      <validity><not_before>%s</not_before><not_after>%s</not_after></validity>\n' \
    "$not_before" "$not_after"
  printf '      <allow_rule>\n        <domains><id>%s</id></domains>\n' "$DOMAIN"
  case $n in
    world)
      topics publish dronegame/frame dronegame/progress dronegame/status 'dronegame/negotiation/*'
      topics subscribe dronegame/trajectory dronegame/command dronegame/status ;;
    monitor)
      topics publish dronegame/status
      topics subscribe dronegame/frame dronegame/status dronegame/plan ;;
    launcher)
      topics subscribe dronegame/progress dronegame/status ;;
    planner-*)
      topics publish dronegame/trajectory dronegame/command dronegame/status dronegame/plan
      topics subscribe dronegame/status "dronegame/negotiation/${n#planner-}" ;;
  esac
  printf '      </allow_rule>\n      <default>DENY</default>\n    </grant>\n'
}

permissions_doc() {  # permissions_doc NAME... : a document with these participants' grants
  printf '<?xml version="1.0" encoding="UTF-8"?>\n'
  printf '<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"\n'
  printf '     xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-Security/20170801/omg_shared_ca_permissions.xsd">\n'
  printf '  <permissions>\n'
  local n
  for n in "$@"; do grant "$n"; done
  printf '  </permissions>\n</dds>\n'
}

for n in "${names[@]}"; do
  mkdir "$n"
  permissions_doc "$n" > "$n/permissions.xml"
done

# One job per participant: key + certificate in one openssl process (req -CA, OpenSSL >= 3.0),
# then its signed permissions; JOBS jobs at a time. The governance is one more job.
job() {
  set -euo pipefail
  if [ "$1" = governance ]; then
    openssl smime -sign -text -md sha256 -signer ca.pem -inkey ca.key \
      -in governance.xml -out governance.p7s
    return
  fi
  openssl req -new -newkey ec -pkeyopt ec_paramgen_curve:prime256v1 -noenc \
    -keyout "$1/key.pem" -out "$1/cert.pem" -CA ca.pem -CAkey ca.key -sha256 \
    -days "$VALID_DAYS" -extensions id_ext -subj "/O=$ORG/CN=$1" 2>"$1/req.err" ||
    { cat "$1/req.err" >&2; rm -f "$1/req.err"; return 1; }
  rm -f "$1/req.err"
  openssl smime -sign -text -md sha256 -signer ca.pem -inkey ca.key \
    -in "$1/permissions.xml" -out "$1/permissions.p7s"
}
export -f job
export VALID_DAYS ORG
printf '%s\n' governance "${names[@]}" | xargs -P "$JOBS" -n 1 bash -c 'job "$1"' _

[ "${DRONEGAME_KEEP_CA_KEY:-0}" = 1 ] || rm -f ca.key
rm -f openssl.cnf
echo "$DIR: CA, ${#names[@]} identities and permissions, governance (run $RUN_ID, domain $DOMAIN;" \
  "protection: data $DATA, metadata $META, rtps $RTPS, discovery $DISC, liveliness $LIVE)"
