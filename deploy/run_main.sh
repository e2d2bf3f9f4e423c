#!/usr/bin/env bash
# The main job. Until the services of the closed-loop issue exist it runs what exists:
# synthetic sensor streams on DDS recorded by svr_recorder and inspected with the svr CLI,
# then the world engine's views of the twin and physical MoCAM worlds and the cut-in scenario
# (bag and pictures in out/main).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SVR_BUILD_DIR:-$root/build}"
seconds="${SVR_MAIN_SECONDS:-5}"
export SVR_DOMAIN_ID="${SVR_DOMAIN_ID:-42}"

"$root/deploy/build.sh"
svr="$build/tools/svr/svr"
demo="$build/tools/demo_sensors/svr_demo_sensors"

out="${SVR_MAIN_OUT:-$root/out/main}"
bag="$out/bag"
rm -rf "$bag"
mkdir -p "$out"
echo "== main: starting svr_recorder (every topic, to $bag) and svr_demo_sensors on domain $SVR_DOMAIN_ID"
"$build/services/recorder/node/svr_recorder" --all -o "$bag" &
recorder_pid=$!
"$demo" --config "$root/deploy/config/demo_sensors.yaml" &
demo_pid=$!
trap 'kill -TERM $demo_pid $recorder_pid 2>/dev/null || true' EXIT

echo "== main: svr topic list"
"$svr" topic list --wait 2
echo "== main: svr node list"
"$svr" node list --wait 1
echo "== main: svr topic echo /svr/demo/imu --count 1"
"$svr" topic echo /svr/demo/imu --count 1
echo "== main: svr topic hz /svr/demo/imu for ${seconds} s"
"$svr" topic hz /svr/demo/imu --duration "$seconds" | tee /tmp/svr_main_hz.txt
echo "== main: svr topic bw /svr/demo/lidar/points for ${seconds} s"
"$svr" topic bw /svr/demo/lidar/points --duration "$seconds"

echo "== main: stopping svr_demo_sensors (SIGTERM)"
kill -TERM "$demo_pid"
set +e
wait "$demo_pid"
demo_exit=$?
set -e
echo "== main: stopping svr_recorder (SIGTERM)"
kill -TERM "$recorder_pid"
set +e
wait "$recorder_pid"
recorder_exit=$?
set -e
trap - EXIT
echo "== main: svr bag info $bag"
"$svr" bag info "$bag"

echo "== main: world engine pictures in $out"
"$svr" world render "$root/deploy/worlds/mocam_city.yaml" --physical "$root/deploy/worlds/mocam_city.physical.yaml" \
    --x -5.0 --y -0.675 --out "$out/world" | tail -n 2
"$svr" world scenario "$root/deploy/scenarios/cut_in.yaml" --out "$out/cut_in" --frame-period 1 | tail -n 3

rate="$(grep 'average rate' /tmp/svr_main_hz.txt | tail -n 1 | awk '{print $3}')"
received="$(grep -o 'received [0-9]* messages' /tmp/svr_main_hz.txt | awk '{print $2}')"
echo
echo "| item | value |"
echo "|---|---|"
echo "| IMU rate seen by svr topic hz | ${rate:-none} Hz |"
echo "| IMU messages received | ${received:-0} |"
echo "| svr_demo_sensors exit code after SIGTERM | $demo_exit |"
echo "| svr_recorder exit code after SIGTERM | $recorder_exit |"
echo "| messages in the bag | $("$svr" bag info "$bag" | awk '/^Messages:/ {print $2}') |"
echo "| world engine pictures | $out |"
[[ "$demo_exit" -eq 0 && "$recorder_exit" -eq 0 && -n "$rate" ]]
