# Sourced by the table generators of scripts/accuracy (scripts/tables/*): each prints one
# Markdown table of docs/ACCURACY.md on stdout, from the commands written in it. scripts/accuracy
# sets CLI (saccade-cli), OUT (the sequences' folder, out/accuracy) and SHARED (../shared).
set -euo pipefail
: "${CLI:?}" "${OUT:?}" "${SHARED:?}"

# sequence NAME DEMO-ARGS...: generates $OUT/NAME with `saccade-cli demo DEMO-ARGS` unless it is there.
sequence() {
  local name="$1"; shift
  [ -f "$OUT/$name/session.saccade" ] && return 0
  echo "scripts/accuracy: generating $name (saccade-cli demo $*)" >&2
  "$CLI" demo "$@" -o "$OUT/$name" >/dev/null
}

# json ARGS...: saccade-cli ARGS, its JSON on stdout (the command fails loudly).
json() { "$CLI" "$@"; }

# cached_json KEY ARGS...: as json, but a second table that asks for the same KEY with the
# same saccade-cli binary reads the first one's output ($OUT/.tables/KEY.json).
cached_json() {
  local key="$1"; shift
  local dir="$OUT/.tables" stamp
  mkdir -p "$dir"
  stamp="$(md5sum <"$CLI" | cut -d' ' -f1) $*"
  if [ -f "$dir/$key.json" ] && [ "$(cat "$dir/$key.stamp" 2>/dev/null)" = "$stamp" ]; then
    cat "$dir/$key.json"
    return 0
  fi
  "$CLI" "$@" >"$dir/$key.json.tmp"
  mv "$dir/$key.json.tmp" "$dir/$key.json"
  printf '%s' "$stamp" >"$dir/$key.stamp"
  cat "$dir/$key.json"
}

# rig_calibrations: RIG_RUNS[0..2], the JSON of `calibrate event-rgb` on calibration-rig seeds 1-3
# (20 poses, 640x480 events, 1440x1080 RGB), made once for the tables that share them.
rig_calibrations() {
  RIG_RUNS=()
  local s
  for s in 1 2 3; do
    sequence "rig$s" calibration-rig --seed "$s"
    RIG_RUNS+=("$(cached_json "calibrate-rig$s" calibrate event-rgb --session "$OUT/rig$s/session.saccade" --json)")
  done
}

# The drone-obstacle scenes of the obstacle tables: folder|label|demo options (seed 1, 2 s).
# shellcheck disable=SC2034
DRONE_SCENES=("do-ball|ball, hovering|" "do-ball-moving|ball, moving drone|--option moving=true"
              "do-ball-approach|ball approaching, hovering|--option approach=true"
              "do-bottle|bottle, hovering|--option bottle=true"
              "do-bottle-moving|bottle, moving drone|--option bottle=true --option moving=true")
