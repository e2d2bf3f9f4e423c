#!/usr/bin/env bash
# Interoperability test: a bag written by SVR is read by @foxglove/rosbag2 (over sql.js) and
# decoded by @foxglove/rosmsg2-serialization with the standard ROS 2 definitions — software
# nobody here wrote. Installs its npm packages itself (pinned in package.json) into the build tree.
# Usage: run_interop.sh <build dir> <fixture program>
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$1/interop"
fixture="$2"
command -v node >/dev/null || { echo "interop: node is not installed (deploy/packages.txt lists nodejs)" >&2; exit 1; }
command -v npm >/dev/null || { echo "interop: npm is not installed" >&2; exit 1; }
mkdir -p "$work"
if ! cmp -s "$here/package.json" "$work/package.json" || [[ ! -d "$work/node_modules/@foxglove/rosbag2" ]]; then
  cp "$here/package.json" "$work/package.json"
  echo "interop: npm install (pinned versions) into $work"
  (cd "$work" && npm install --no-audit --no-fund --loglevel=error)
fi
rm -rf "$work/bag"
"$fixture" "$work/bag" "$work/expected.json"
NODE_PATH="$work/node_modules" node "$here/read_bag.js" "$work/bag/bag_0.db3" "$work/expected.json"
