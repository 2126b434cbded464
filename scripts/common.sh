# Shared by scripts/test, scripts/demo and scripts/bench: install dependencies,
# configure and build one tree. Source it; it defines saccade_build DIR [cmake args...].
set -euo pipefail
SACCADE_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

saccade_build() {
  local dir="$1"; shift
  "$SACCADE_ROOT/scripts/setup-deps"
  if [ ! -f "$dir/build.ninja" ]; then
    cmake -S "$SACCADE_ROOT" -B "$dir" -G Ninja "$@" >"$dir.configure.log" 2>&1 || {
      cat "$dir.configure.log"; return 1; }
  fi
  # SACCADE_BUILD_TARGETS: build only these targets (space-separated), not everything.
  local targets=()
  [ -n "${SACCADE_BUILD_TARGETS:-}" ] && read -r -a targets <<<"$SACCADE_BUILD_TARGETS" && targets=(--target "${targets[@]}")
  cmake --build "$dir" --parallel "${SACCADE_JOBS:-2}" "${targets[@]}"
}
