#!/usr/bin/env bash
# Runs one scenario in closed loop, each part its own process on a private DDS domain:
#   svr_sensor_gateway (sim source: the physical world, /clock), svr_colocation (LIS, or the
#   virtual world's ground-truth passthrough), svr_virtual_world (the twin), svr_policy (the
#   expert, or the driver chosen), and optionally svr_recorder.
# Waits for the scenario's end, stops everything with SIGTERM, prints the virtual world's
# summary and exits 0 if the scenario passed, 3 if it failed, 1 on any other error.
#
#   deploy/run_scenario.sh [--scenario NAME|PATH] [--driver expert|cruise|cil] [--model FILE]
#                          [--cil-camera ar|real] [--rtf F]
#                          [--colocation lis|lio|lio_gicp|passthrough] [--synthesis] [--save-ar N]
#                          [--record BAG_DIR] [--out DIR] [--timeout S]
# With colocation (default lis) the robot starts standing (IMU initialisation) and the policy
# brakes until the first pose; passthrough keeps the scenario's flying start. --synthesis also
# runs svr_synthesis (AR images on /svr/ar/camera/image); --save-ar N (implies --synthesis) has
# it write every N-th AR image and its real camera frame as PNG into OUT/ar_frames.
# --driver cil drives with the learned policy of --model FILE (required) on the AR image
# (--cil-camera ar, the default: implies --synthesis) or the real camera image (real); the
# gateway then starts in drive mode auto_policy, so that it takes the policy's commands.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SVR_BUILD_DIR:-$root/build}"
scenario="cut_in"
driver="expert"
rtf="1.0"
record=""
out="$root/out/scenario"
timeout_s=""
colocation="lis"
synthesis=""
save_ar=""
model=""
cil_camera="ar"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --scenario) scenario="$2"; shift 2 ;;
    --driver) driver="$2"; shift 2 ;;
    --model) model="$2"; shift 2 ;;
    --cil-camera) cil_camera="$2"; shift 2 ;;
    --rtf) rtf="$2"; shift 2 ;;
    --record) record="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --timeout) timeout_s="$2"; shift 2 ;;
    --colocation) colocation="$2"; shift 2 ;;
    --synthesis) synthesis=1; shift ;;
    --save-ar) synthesis=1; save_ar="$2"; shift 2 ;;
    -h|--help) sed -n 2,19p "$0"; exit 0 ;;
    *) echo "run_scenario.sh: unknown argument '$1' (see --help)" >&2; exit 1 ;;
  esac
done
if [[ -n "$save_ar" && ! "$save_ar" =~ ^[1-9][0-9]*$ ]]; then
  echo "run_scenario.sh: --save-ar needs a positive whole number of AR frames, got '$save_ar'" >&2; exit 1
fi
if [[ "$scenario" != */* && "$scenario" != *.yaml ]]; then scenario="$root/deploy/scenarios/$scenario.yaml"; fi
[[ -f "$scenario" ]] || { echo "run_scenario.sh: no scenario file $scenario" >&2; exit 1; }
scenario="$(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
case "$driver" in
  expert|cruise) [[ -z "$model" ]] || { echo "run_scenario.sh: --model is for --driver cil, not $driver" >&2; exit 1; } ;;
  cil)
    [[ -n "$model" ]] || { echo "run_scenario.sh: --driver cil needs --model FILE (a model saved by svr_cil)" >&2; exit 1; }
    [[ -f "$model" ]] || { echo "run_scenario.sh: no model file $model" >&2; exit 1; }
    model="$(cd "$(dirname "$model")" && pwd)/$(basename "$model")"
    case "$cil_camera" in
      ar) synthesis=1 ;;
      real) ;;
      *) echo "run_scenario.sh: --cil-camera must be ar or real, got '$cil_camera'" >&2; exit 1 ;;
    esac ;;
  *) echo "run_scenario.sh: --driver must be expert, cruise or cil, got '$driver'" >&2; exit 1 ;;
esac
case "$colocation" in
  lis|lio|lio_gicp|passthrough) ;;
  *) echo "run_scenario.sh: --colocation must be lis, lio, lio_gicp or passthrough, got '$colocation'" >&2; exit 1 ;;
esac
for binary in services/sensor_gateway/node/svr_sensor_gateway services/virtual_world/node/svr_virtual_world \
              services/policy/node/svr_policy services/colocation/node/svr_colocation; do
  [[ -x "$build/$binary" ]] || { echo "run_scenario.sh: $build/$binary is missing: run deploy/build.sh" >&2; exit 1; }
done
# A private domain per run unless the caller chose one: two runs must not see each other.
export SVR_DOMAIN_ID="${SVR_DOMAIN_ID:-$(( 100 + RANDOM % 100 ))}"
mkdir -p "$out"
name="$(basename "$scenario" .yaml)"
duration="$(awk '/^duration_s:/ {print $2}' "$scenario")"
if [[ -z "$timeout_s" ]]; then
  # Wall time allowed: the scenario at the real-time factor (or 1 if as fast as possible), plus start-up.
  timeout_s="$(awk -v d="${duration:-60}" -v r="$rtf" 'BEGIN { f = (r > 0 && r < 1) ? 1 / r : 1; printf "%d", d * f + 60 }')"
fi

pids=()
stop_all() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap stop_all EXIT

echo "== scenario $name (driver $driver, colocation $colocation, real-time factor $rtf, domain $SVR_DOMAIN_ID); logs in $out"
if [[ -n "$record" ]]; then
  rm -rf "$record"
  "$build/services/recorder/node/svr_recorder" --all -o "$record" > "$out/recorder.log" 2>&1 &
  pids+=($!)
fi
gateway_flags=()
policy_flags=()
if [[ "$driver" == cil ]]; then
  gateway_flags=(--mode auto_policy)
  policy_flags=(--model "$model" --image-topic "/svr/$cil_camera/camera/image")
fi
world_flags=(--ego-pose passthrough)
if [[ "$colocation" != passthrough ]]; then
  gateway_flags+=(--start-at-rest)
  policy_flags+=(--hold-without-pose)
  world_flags=(--ego-pose colocation)
  "$build/services/colocation/node/svr_colocation" -c "$root/deploy/config/colocation.yaml" --scenario "$scenario" \
      --method "$colocation" > "$out/colocation.log" 2>&1 &
  pids+=($!)
fi
if [[ -n "$synthesis" ]]; then
  [[ -x "$build/services/synthesis/node/svr_synthesis" ]] || { echo "run_scenario.sh: svr_synthesis is not built" >&2; exit 1; }
  synthesis_flags=()
  if [[ -n "$save_ar" ]]; then
    rm -rf "$out/ar_frames"
    synthesis_flags=(--save-dir "$out/ar_frames" --save-every "$save_ar")
  fi
  "$build/services/synthesis/node/svr_synthesis" -c "$root/deploy/config/synthesis.yaml" "${synthesis_flags[@]}" \
      > "$out/synthesis.log" 2>&1 &
  pids+=($!)
fi
"$build/services/sensor_gateway/node/svr_sensor_gateway" -c "$root/deploy/config/sensor_gateway.yaml" \
    --scenario "$scenario" --rtf "$rtf" "${gateway_flags[@]}" > "$out/sensor_gateway.log" 2>&1 &
pids+=($!)
"$build/services/policy/node/svr_policy" -c "$root/deploy/config/policy.yaml" --scenario "$scenario" \
    --driver "$driver" "${policy_flags[@]}" > "$out/policy.log" 2>&1 &
pids+=($!)
set +e
# The virtual world decides when the scenario is over; its log is the progress shown here.
timeout --signal=TERM "$timeout_s" "$build/services/virtual_world/node/svr_virtual_world" \
    -c "$root/deploy/config/virtual_world.yaml" --scenario "$scenario" --exit-when-finished "${world_flags[@]}" \
    --summary "$out/summary.yaml" 2>&1 | tee "$out/virtual_world.log" | grep --line-buffered -v "^|"
status=${PIPESTATUS[0]}
set -e
stop_all
trap - EXIT
echo
grep "^|" "$out/virtual_world.log" || true
if [[ -n "$synthesis" && -f "$out/synthesis.log" ]]; then
  grep -h "^|" "$out/synthesis.log" || true
fi
if [[ -f "$out/colocation.log" ]]; then
  # The colocation's own summary table (state, scans, VR matching error).
  grep -h "^|" "$out/colocation.log" || true
fi
if [[ -f "$out/sensor_gateway.log" ]]; then
  grep -h "achieved real-time factor\|drive commands received" "$out/sensor_gateway.log" | sed 's/^.*\] //' || true
fi
if [[ "$driver" == cil && -f "$out/policy.log" ]]; then
  grep -h "stopped: camera images\|stopped: cil" "$out/policy.log" | sed 's/^.*\] //' || true
fi
case "$status" in
  0) echo "== $name: passed"; exit 0 ;;
  3) echo "== $name: FAILED (see the summary above)"; exit 3 ;;
  124) echo "== $name: timed out after $timeout_s s" >&2; exit 1 ;;
  *) echo "== $name: svr_virtual_world exited with $status (see $out/virtual_world.log)" >&2; exit 1 ;;
esac
