#!/usr/bin/env bash
# Every service README has the same headings, in this order (others may stand between them):
# Overview, Run, Topics, Parameters, Diagnostics, Known limits.
# Usage: check_service_readmes.sh ROOT. Exits 1 naming each README that differs, 2 on bad usage.
set -uo pipefail
if [[ $# -ne 1 || ! -d "$1/services" ]]; then
  echo "usage: $0 ROOT   (ROOT: a source tree with services/)" >&2
  exit 2
fi
cd "$1" || exit 2
required=("Overview" "Run" "Topics" "Parameters" "Diagnostics" "Known limits")
problems=0
for dir in services/*/; do
  readme="${dir}README.md"
  if [[ ! -f "$readme" ]]; then
    echo "service readmes: $dir has no README.md"
    problems=$((problems + 1))
    continue
  fi
  mapfile -t headings < <(sed -n 's/^## //p' "$readme")
  next=0
  for heading in "${headings[@]}"; do
    if ((next < ${#required[@]})) && [[ "$heading" == "${required[$next]}" ]]; then next=$((next + 1)); fi
  done
  if ((next < ${#required[@]})); then
    echo "service readmes: $readme lacks '## ${required[$next]}' (in the order: ${required[*]}); it has: ${headings[*]}"
    problems=$((problems + 1))
  fi
done
if ((problems > 0)); then
  echo "service readmes: $problems README(s) without the common headings"
  exit 1
fi
echo "service readmes: every service README has ${required[*]}"
