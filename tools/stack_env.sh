# Sourced (bash) by the scripts that start the planner stack beside a client of their own: tools/demo.sh,
# tools/rviz_screenshot.sh, bench/run_planner_bench.sh, bench/run_soak.sh. One place for the environment
# (Debian's python3, the devel space, a private ROS_HOME, a master on a free port) and for starting and stopping
# process groups, so that every process a script starts goes when it ends.
#
#   stack_env BUILD_DIR WORK    PATH, the devel space of BUILD_DIR, ROS_HOME=WORK/ros_home, ROS_MASTER_URI on a
#                               free loopback port (STACK_PORT)
#   start_group LOG CMD...      CMD in a process group of its own (setsid), output to LOG; its pid is appended to
#                               STACK_PIDS and left in LAST_PID
#   start_stack LOG ARGS...     roslaunch -p STACK_PORT lifelong_nav stack.launch ARGS (a start_group); STACK_PID
#   wait_services TRIES S...    polls every 0.2 s until every service S is advertised; 1 after TRIES polls or when
#                               the stack's roslaunch has exited
#   stop_groups                 SIGINT to every group of STACK_PIDS, up to 10 s, then SIGKILL (set as the EXIT trap
#                               by the scripts)

stack_env() {
  local build_dir="$1" work="$2"
  export PATH="/usr/bin:/bin:/usr/sbin:/sbin:$PATH"  # Debian's python3 (rospy), not a pyenv one
  if [ ! -f "$build_dir/devel/setup.bash" ]; then
    echo "$build_dir/devel/setup.bash is missing: run make build" >&2
    return 1
  fi
  set +u
  # shellcheck disable=SC1091
  source "$build_dir/devel/setup.bash"
  set -u
  mkdir -p "$work/ros_home"
  export ROS_HOME="$work/ros_home" ROS_LOG_DIR="$work/ros_home/log" ROS_HOSTNAME=localhost
  unset ROS_IP
  STACK_PORT=$(/usr/bin/python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
  export ROS_MASTER_URI="http://localhost:$STACK_PORT"
}

STACK_PIDS=()
STACK_PID=""
start_group() {
  local log="$1"
  shift
  setsid "$@" > "$log" 2>&1 < /dev/null &
  LAST_PID=$!
  STACK_PIDS+=("$LAST_PID")
}

start_stack() {
  local log="$1"
  shift
  start_group "$log" roslaunch -p "$STACK_PORT" lifelong_nav stack.launch "$@"
  STACK_PID=$LAST_PID
}

wait_services() {
  local tries="$1" s up ok
  shift
  for _ in $(seq "$tries"); do
    if [ -n "$STACK_PID" ] && ! kill -0 "$STACK_PID" 2> /dev/null; then return 1; fi
    up=$(rosservice list 2> /dev/null || true)
    ok=1
    for s in "$@"; do grep -qx "$s" <<< "$up" || ok=0; done
    [ "$ok" = 1 ] && return 0
    sleep 0.2
  done
  return 1
}

stop_groups() {
  local p
  for p in "${STACK_PIDS[@]}"; do kill -INT -- "-$p" 2> /dev/null || true; done
  for _ in $(seq 50); do
    local alive=0
    for p in "${STACK_PIDS[@]}"; do kill -0 "$p" 2> /dev/null && alive=1; done
    [ "$alive" = 0 ] && break
    sleep 0.2
  done
  for p in "${STACK_PIDS[@]}"; do
    kill -KILL -- "-$p" 2> /dev/null || true
    wait "$p" 2> /dev/null || true
  done
  STACK_PIDS=()
  STACK_PID=""
}
