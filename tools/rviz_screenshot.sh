#!/bin/bash
# make screenshot: rviz with config/lifelong_nav.rviz under Xvfb beside stack.launch, while the robot drives a
# navigate goal; writes the screen to OUT (default docs/img/rviz_<map>.png). Needs rviz, xvfb, x11-apps, imagemagick
# (the Makefile's screenshot target installs them).
#   BUILD_DIR=build MAP=house GOAL=D5 OUT=docs/img/rviz_house.png bash tools/rviz_screenshot.sh
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="$(cd "${BUILD_DIR:-$ROOT/build}" && pwd)"
MAP="${MAP:-house}"
GOAL="${GOAL:-D5}"
OUT="${OUT:-$ROOT/docs/img/rviz_$MAP.png}"
WORK="$BUILD_DIR/screenshot"
export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"
set +u
# shellcheck disable=SC1091
source "$BUILD_DIR/devel/setup.bash"
set -u
rm -rf "$WORK" && mkdir -p "$WORK"
export ROS_HOME="$WORK/ros_home" ROS_HOSTNAME=localhost
port=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://localhost:$port"
display=":$((90 + RANDOM % 9))"
PIDS=()
cleanup() { for p in "${PIDS[@]}"; do kill -INT -- "-$p" 2> /dev/null || true; done; sleep 2
  for p in "${PIDS[@]}"; do kill -KILL -- "-$p" 2> /dev/null || true; done; }
trap cleanup EXIT
setsid Xvfb "$display" -screen 0 1400x900x24 -nolisten tcp > "$WORK/xvfb.log" 2>&1 &
PIDS+=($!)
setsid roslaunch -p "$port" lifelong_nav stack.launch map:="$ROOT/maps/$MAP.yaml" real_time_factor:=2 \
  state_dir:="$WORK/state" > "$WORK/stack.log" 2>&1 < /dev/null &
PIDS+=($!)
for _ in $(seq 300); do rosservice list 2> /dev/null | grep -q '^/dqn_planner/plan$' && break; sleep 0.2; done
DISPLAY="$display" setsid roslaunch lifelong_nav rviz.launch > "$WORK/rviz.log" 2>&1 < /dev/null &
PIDS+=($!)
sleep 8
rosrun lifelong_nav stack_client navigate "$GOAL" > "$WORK/navigate.json" 2> "$WORK/navigate.log" < /dev/null &
sleep "${DRIVE_SECONDS:-12}"
DISPLAY="$display" xwd -root -silent > "$WORK/screen.xwd"
mkdir -p "$(dirname "$OUT")"
/usr/bin/convert "$WORK/screen.xwd" "$WORK/screen.png"
mv "$WORK/screen.png" "$OUT"
echo "$OUT"
