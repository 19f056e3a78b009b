#!/usr/bin/env bash
# Starts the real volscope viewer window under Xvfb, lets it accumulate frames,
# and takes a screenshot of the whole screen with ImageMagick's `import`.
#
#   tests/window-screenshot.sh VOLSCOPE_BINARY OUT.png [PRESET | lesson=N] [SECONDS]
#
# With lesson=N the window opens as `volscope lesson N` (the Lessons window on
# lesson N) instead of `volscope view --preset PRESET`.
# A window manager (openbox) runs when installed, so the window gets keyboard
# focus as on a desktop. Environment:
#   KEYS=ctrl+s       keys xdotool presses in the window once the wait is over
#                     (then the script waits 5 s more before the screenshot)
#   SHOTS=DIR         the viewer's --screenshot-dir (default: a temporary folder)
# Needs: xvfb, imagemagick, x11-utils, and a Vulkan (mesa-vulkan-drivers) or
# OpenGL driver; xdotool for KEYS.
set -euo pipefail
bin=$1
out=$2
preset=${3:-scratchapixel_homogeneous}
wait_secs=${4:-12}

display=":$((100 + $$ % 400))"
runtime=$(mktemp -d)
chmod 700 "$runtime"
export XDG_RUNTIME_DIR=$runtime
vpid=""
wmpid=""
cleanup() {
  [ -n "$vpid" ] && kill "$vpid" 2>/dev/null || true
  [ -n "$wmpid" ] && kill "$wmpid" 2>/dev/null || true
  kill "$xpid" 2>/dev/null || true
  rm -rf "$runtime"
}
Xvfb "$display" -screen 0 1400x900x24 -nolisten tcp >/dev/null 2>&1 &
xpid=$!
trap cleanup EXIT
for _ in $(seq 50); do
  DISPLAY=$display xdpyinfo >/dev/null 2>&1 && break || sleep 0.1
done
if command -v openbox >/dev/null 2>&1; then
  DISPLAY=$display openbox >/dev/null 2>&1 &
  wmpid=$!
fi
if [[ $preset == lesson=* ]]; then
  args=(lesson "${preset#lesson=}")
else
  args=(view --preset "$preset")
fi
DISPLAY=$display "$bin" "${args[@]}" --screenshot-dir "${SHOTS:-$runtime}" >"$runtime/viewer.log" 2>&1 &
vpid=$!
sleep "$wait_secs"
if ! kill -0 "$vpid" 2>/dev/null; then
  echo "the viewer exited early:" >&2
  cat "$runtime/viewer.log" >&2
  exit 1
fi
if [ -n "${KEYS:-}" ]; then
  # Focus the viewer's window as a click would, then press the keys (XTEST:
  # real key events, as a keyboard gives, not events sent to one window).
  wid=$(DISPLAY=$display xdotool search --sync --name '^volscope' | head -n 1)
  DISPLAY=$display xdotool windowactivate --sync "$wid"
  # shellcheck disable=SC2086 # KEYS is a list of key names
  DISPLAY=$display xdotool key --clearmodifiers $KEYS
  sleep 5
fi
DISPLAY=$display import -window root "$out"
echo "screenshot written to $out"
