#!/bin/bash
# make screenshot: rviz with config/lifelong_nav.rviz under Xvfb beside stack.launch, while the robot drives a
# navigate goal; writes the screen to OUT (default docs/img/rviz_<map>.png). Needs rviz, xvfb, x11-apps, imagemagick
# (the Makefile's screenshot target installs them).
#   BUILD_DIR=build MAP=house GOAL=D5 OUT=docs/img/rviz_house.png bash tools/rviz_screenshot.sh
#   NAV_ARGS="--box hall_box 5.55 0 0.4 1.6 --box-when-next X1" MAP=house_loop GOAL=D3 DRIVE_SECONDS=30 \
#     OUT=docs/img/rviz_house_loop_blocked.png bash tools/rviz_screenshot.sh   (a corridor blocked while driving)
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
MAP="${MAP:-house}"
GOAL="${GOAL:-D5}"
OUT="${OUT:-$ROOT/docs/img/rviz_$MAP.png}"
WORK="$BUILD_DIR/screenshot"
rm -rf "$WORK" && mkdir -p "$WORK"
# shellcheck source=stack_env.sh
source "$ROOT/tools/stack_env.sh"
stack_env "$BUILD_DIR" "$WORK"
trap stop_groups EXIT
display=":$((90 + RANDOM % 9))"
start_group "$WORK/xvfb.log" Xvfb "$display" -screen 0 1400x900x24 -nolisten tcp
start_stack "$WORK/stack.log" map:="$ROOT/maps/$MAP.yaml" real_time_factor:=2 state_dir:="$WORK/state"
wait_services 300 /dqn_planner/plan || { tail -n 20 "$WORK/stack.log" >&2; exit 1; }
DISPLAY="$display" start_group "$WORK/rviz.log" roslaunch lifelong_nav rviz.launch
sleep 8
# shellcheck disable=SC2086 # NAV_ARGS is a list of arguments
start_group "$WORK/navigate.log" rosrun lifelong_nav stack_client navigate "$GOAL" ${NAV_ARGS:-}
sleep "${DRIVE_SECONDS:-12}"
DISPLAY="$display" xwd -root -silent > "$WORK/screen.xwd"
mkdir -p "$(dirname "$OUT")"
/usr/bin/convert "$WORK/screen.xwd" "$WORK/screen.png"
mv "$WORK/screen.png" "$OUT"
echo "$OUT"
