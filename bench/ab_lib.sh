# Shared by bench/instructions.sh and bench/cpu_ab.sh (sourced): one in-process run of a config
# with two builds, or one build with two settings, and whether their trajectories are the same.
#
# ab_setup NAME OUT_DEFAULT NEED_BEFORE DEFAULT_ARGS... -- ARGS...
#   NAME for messages; OUT_DEFAULT the output directory unless $OUT; NEED_BEFORE 1 when $BEFORE
#   is required; the config and its settings are ARGS, or DEFAULT_ARGS when there are none.
#   Sets: ab_repo, ab_config, ab_args (the settings), ab_out, ab_builds (BIN, then BEFORE if
#   given), ab_side0 / ab_side1 (--set KEY=VALUE from $BIN_SET / $BEFORE_SET, space separated).
#   Bad input: a message and exit 2.
ab_setup() {
  local name=$1 out_default=$2 need_before=$3
  shift 3
  local defaults=()
  while [ $# -gt 0 ] && [ "$1" != -- ]; do defaults+=("$1"); shift; done
  [ $# -gt 0 ] && shift  # the --
  [ $# -gt 0 ] || set -- "${defaults[@]}"
  ab_name=$name
  ab_config=$(realpath -m "$1"); shift
  [ -f "$ab_config" ] || { echo "$name: no config $ab_config" >&2; exit 2; }
  ab_args=("$@")
  ab_out=$(realpath -m "${OUT:-$out_default}")
  mkdir -p "$ab_out"
  if [ "$need_before" = 1 ] && [ -z "${BEFORE:-}" ]; then
    echo "$name: set BEFORE to the other build's dronegame" >&2; exit 2
  fi
  ab_builds=("$(realpath -m "${BIN:-$ab_repo/build/bin/dronegame}")")
  [ -n "${BEFORE:-}" ] && ab_builds+=("$(realpath -m "$BEFORE")")
  local b kv kvs
  for b in "${ab_builds[@]}"; do [ -x "$b" ] || { echo "$name: no executable $b" >&2; exit 2; }; done
  ab_side0=(); ab_side1=()
  read -ra kvs <<< "${BIN_SET:-}"
  for kv in "${kvs[@]+"${kvs[@]}"}"; do ab_side0+=(--set "$kv"); done
  read -ra kvs <<< "${BEFORE_SET:-}"
  for kv in "${kvs[@]+"${kvs[@]}"}"; do ab_side1+=(--set "$kv"); done
}

# ab_command Q [distributed]: the run of side Q (0: BIN, 1: BEFORE) into $ab_out/run.Q, as the
# array ab_cmd: in-process with $ab_threads solver threads (default one), or with `distributed`
# the distributed run of the config as given.
ab_command() {
  local q=$1
  if [ "${2:-}" = distributed ]; then
    ab_cmd=("${ab_builds[$q]}" run "$ab_config" --out "$ab_out/run.$q" --replace "${ab_args[@]+"${ab_args[@]}"}")
  else
    ab_cmd=("${ab_builds[$q]}" run "$ab_config" --inprocess --out "$ab_out/run.$q" --replace
            --set solver.threads="${ab_threads:-1}" "${ab_args[@]+"${ab_args[@]}"}")
  fi
  if [ "$q" -eq 0 ]; then
    ab_cmd+=("${ab_side0[@]+"${ab_side0[@]}"}")
  else
    ab_cmd+=("${ab_side1[@]+"${ab_side1[@]}"}")
  fi
}

# ab_label Q: side Q's build and its own settings, for the report
ab_label() {
  if [ "$1" -eq 0 ]; then echo "${ab_builds[0]}${BIN_SET:+ ($BIN_SET)}"; else echo "${ab_builds[1]}${BEFORE_SET:+ ($BEFORE_SET)}"; fi
}

# ab_compare_trajectories: prints whether the two runs' trajectories are the same; exit 1 when
# a run wrote none
ab_compare_trajectories() {
  local rc=0
  cmp -s "$ab_out/run.0/trajectories.csv" "$ab_out/run.1/trajectories.csv" || rc=$?
  case $rc in
    0) echo "trajectories: the same" ;;
    1) echo "trajectories: DIFFERENT" ;;
    *) echo "$ab_name: a run wrote no trajectories.csv (see $ab_out/log.0, $ab_out/log.1)" >&2; exit 1 ;;
  esac
}
