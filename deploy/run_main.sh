#!/usr/bin/env bash
# The main job: the closed loop on the embedded simulated world. The cut-in scenario in the
# MoCAM-like city with the expert driver: sensor gateway (sim source), colocation (LIS with
# the drift term), virtual world and policy as separate processes, recorded by svr_recorder
# and inspected with the svr topic tools while it runs; then the world engine's pictures of
# the twin and physical worlds. Output in out/main. (Synthesis and the learned policy come
# with their issues; see docs/architecture.md.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SVR_BUILD_DIR:-$root/build}"
scenario="${SVR_MAIN_SCENARIO:-cut_in}"
export SVR_DOMAIN_ID="${SVR_DOMAIN_ID:-42}"

"$root/deploy/build.sh"
svr="$build/tools/svr/svr"
out="${SVR_MAIN_OUT:-$root/out/main}"
bag="$out/bag"
rm -rf "$bag" "$out/$scenario"
mkdir -p "$out"

echo "== main: closed loop '$scenario' on domain $SVR_DOMAIN_ID, recorded to $bag"
"$root/deploy/run_scenario.sh" --scenario "$scenario" --record "$bag" --out "$out/$scenario" &
run_pid=$!
trap 'kill -TERM $run_pid 2>/dev/null || true' EXIT
sleep 4
echo "== main: svr node list (while the scenario runs)"
"$svr" node list --wait 3 || true
echo "== main: svr topic list"
"$svr" topic list --wait 3 || true
echo "== main: svr topic hz /svr/real/imu for 3 s"
"$svr" topic hz /svr/real/imu --duration 3 | tail -n 2 || true
echo "== main: svr topic echo /svr/virtual/obstacles --count 1"
"$svr" topic echo /svr/virtual/obstacles --count 1 --timeout 10 | head -n 30 || true
echo "== main: svr topic echo /svr/coloc/status --count 1"
"$svr" topic echo /svr/coloc/status --count 1 --reliable --timeout 10 | head -n 40 || true
set +e
wait "$run_pid"
scenario_exit=$?
set -e
trap - EXIT

echo "== main: svr bag info $bag"
"$svr" bag info "$bag" | head -n 12

echo "== main: world engine pictures in $out"
"$svr" world render "$root/deploy/worlds/mocam_city.yaml" --physical "$root/deploy/worlds/mocam_city.physical.yaml" \
    --x -5.0 --y -0.675 --out "$out/world" | tail -n 2
"$svr" world scenario "$root/deploy/scenarios/$scenario.yaml" --out "$out/$scenario/preview" --frame-period 1 | tail -n 3

summary="$out/$scenario/summary.yaml"
value() { awk -v k="$1:" '$1 == k {print $2}' "$summary" 2>/dev/null; }
echo
echo "| item | value |"
echo "|---|---|"
echo "| scenario | $scenario ($(value passed | sed 's/true/passed/; s/false/FAILED/')) |"
echo "| distance driven | $(value distance_m) m |"
echo "| collisions with virtual agents | $(value collisions) |"
echo "| interventions (left the road) | $(value road_exits) |"
echo "| missed turns | $(value missed_turns) |"
echo "| min time-to-collision | $(value min_time_to_collision_s) s |"
echo "| $(grep -ho "achieved real-time factor [0-9.]*" "$out/$scenario/sensor_gateway.log" | tail -n 1 | sed 's/ \([0-9.]*\)$/ | \1/') |"
echo "| drive commands rejected by the gateway | $(grep -ho "[0-9]* rejected" "$out/$scenario/sensor_gateway.log" | tail -n 1 | awk '{print $1}') |"
echo "| messages in the bag | $("$svr" bag info "$bag" | awk '/^Messages:/ {print $2}') |"
coloc_log="$out/$scenario/colocation.log"
echo "| colocation: final state | $(awk -F'|' '/final state/ {gsub(/ /, "", $3); print $3}' "$coloc_log" 2>/dev/null) |"
echo "| colocation: VR matching error (mean) | $(awk -F'|' '/mean VR matching error/ {print $3}' "$coloc_log" 2>/dev/null | sed 's/^ *//; s/ *$//') |"
echo "| synthesis deviation | not yet (issue 7) |"
echo "| logs, bag and pictures | $out |"
exit "$scenario_exit"
