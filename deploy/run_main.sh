#!/usr/bin/env bash
# The main job: the closed loop on the embedded simulated world, all six services. The cut-in
# scenario in the MoCAM-like city with the expert driver: sensor gateway (sim source),
# colocation (LIS with the drift term), virtual world, synthesis (NC + MAAF, AR images),
# policy and recorder as separate processes, inspected with the svr topic tools while it runs;
# then a handful of AR images with their real camera frames, a top-down plot of the true, the
# twin's and the agents' paths from the bag, and the world engine's pictures of the twin and
# physical worlds, and the AR images' object deviation from the ground truth (svr bag
# synthesis-deviation). Output in out/main. Exit code: the scenario's (0 passed, 3 failed), 1
# if synthesis composited nothing or the plot or the deviation failed. (The learned policy
# comes with its issue; the expert drives from the twin's pose, not from the AR image:
# docs/architecture.md.)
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
# Every 40th AR frame: 5-8 of the 15 Hz camera's 20 s, as many as the virtual world rendered.
"$root/deploy/run_scenario.sh" --scenario "$scenario" --synthesis --save-ar 40 --record "$bag" \
    --out "$out/$scenario" &
run_pid=$!
trap 'kill -TERM $run_pid 2>/dev/null || true' EXIT
sleep 4
echo "== main: svr node list (while the scenario runs)"
"$svr" node list --wait 3 || true
echo "== main: svr topic list"
"$svr" topic list --wait 3 || true
echo "== main: svr topic hz /svr/real/imu for 3 s"
"$svr" topic hz /svr/real/imu --duration 3 | tail -n 2 || true
echo "== main: svr topic hz /svr/ar/camera/image for 3 s (synthesis's AR images)"
"$svr" topic hz /svr/ar/camera/image --duration 3 | tail -n 2 || true
echo "== main: svr topic echo /svr/virtual/obstacles --count 1"
"$svr" topic echo /svr/virtual/obstacles --count 1 --timeout 10 --duration 10 | head -n 30 || true
echo "== main: svr topic echo /svr/coloc/status --count 1"
"$svr" topic echo /svr/coloc/status --count 1 --reliable --timeout 10 --duration 10 | head -n 40 || true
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

echo "== main: AR images and their real camera frames in $out/$scenario/ar_frames"
ls "$out/$scenario/ar_frames" 2>/dev/null | tr '\n' ' '
echo
echo "== main: svr bag plot-trajectory (the world from above: true, twin and agent paths)"
world_file="$(dirname "$root/deploy/scenarios/$scenario.yaml")/$(awk '/^world:/ {print $2}' "$root/deploy/scenarios/$scenario.yaml")"
set +e
"$svr" bag plot-trajectory "$bag" --world "$world_file" --out "$out/$scenario/trajectory.png"
plot_exit=$?
echo "== main: svr bag synthesis-deviation (where the AR images put the agents vs the ground truth)"
"$svr" bag synthesis-deviation "$bag" > "$out/$scenario/synthesis_deviation.md"
deviation_exit=$?
cat "$out/$scenario/synthesis_deviation.md"
set -e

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
# Synthesis as measured by svr_synthesis itself (its summary table at exit) against the real
# camera frames the recorder got, and its object deviation (OD, docs/synthesis.md) from the bag.
syn_log="$out/$scenario/synthesis.log"
syn() { awk -F'|' -v k="$1" '$2 == " " k " " {print $3}' "$syn_log" 2>/dev/null | sed 's/^ *//; s/ *$//'; }
ar_frames="$(syn "AR frames" | awk '{print $1}' || true)"
ar_fallbacks="$(syn "AR frames" | sed -n 's/.*(\([0-9]*\) with a fallback transform).*/\1/p' || true)"
camera_frames="$("$svr" bag info "$bag" | awk '$1 == "/svr/real/camera/image" {print $3}' || true)"
echo "| synthesis ($(syn synthesis)): AR frames / real camera frames in the bag | ${ar_frames:-0} / ${camera_frames:-0} |"
echo "| synthesis: AR frames with a fallback transform | ${ar_fallbacks:-?} ($(awk -v f="${ar_fallbacks:-0}" -v n="${ar_frames:-0}" 'BEGIN { printf "%.0f", (n > 0 ? 100 * f / n : 0) }') %) |"
echo "| synthesis: mean time per AR frame | $(syn "mean time per AR frame" | awk '{ printf "%.1f %s", $1, $2 }') |"
deviation() { awk -F'|' -v k="$1" '$2 == " " k " " {print $3}' "$out/$scenario/synthesis_deviation.md" 2>/dev/null | sed 's/^ *//; s/ *$//'; }
echo "| synthesis: object deviation vs ground truth, mean (OD < 5 %) | $(deviation "mean OD") ($(deviation "OD < 5 % / OD > 10 %" | awk '{print $1, $2}')) over $(deviation "objects evaluated (>= 50 px in the virtual image)") |"
echo "| AR images with their real frames | $(syn "AR frames saved") |"
echo "| top-down trajectory plot | $out/$scenario/trajectory.png |"
echo "| logs, bag and pictures | $out |"
if [[ "$scenario_exit" -ne 0 ]]; then
  exit "$scenario_exit"
fi
if [[ "${ar_frames:-0}" -eq 0 ]]; then
  echo "== main: synthesis composited no AR frame (see $syn_log)" >&2
  exit 1
fi
if [[ "$deviation_exit" -ne 0 ]]; then
  echo "== main: svr bag synthesis-deviation failed with $deviation_exit" >&2
  exit 1
fi
if [[ "$plot_exit" -ne 0 ]]; then
  echo "== main: svr bag plot-trajectory failed with $plot_exit" >&2
  exit 1
fi
exit 0
