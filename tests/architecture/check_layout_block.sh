#!/usr/bin/env bash
# docs/architecture.md's layout block against the tree: every path it names exists (a <name>
# placeholder stands for any folder), and it names every top-level folder, every folder under
# common/, tools/, tests/ and deploy/, and every page under docs/.
# Usage: check_layout_block.sh ROOT. Exits 1 listing what differs, 2 on bad usage.
set -uo pipefail
if [[ $# -ne 1 || ! -f "$1/docs/architecture.md" ]]; then
  echo "usage: $0 ROOT   (ROOT: a source tree with docs/architecture.md)" >&2
  exit 2
fi
cd "$1" || exit 2
block="$(awk '/^## Layout/ {in_section=1; next} in_section && /^## / {exit} in_section && /^```/ {if (inside) exit; inside=1; next} inside {print}' docs/architecture.md)"
if [[ -z "$block" ]]; then
  echo "layout block: docs/architecture.md has no code block under '## Layout'"
  exit 1
fi
mapfile -t listed < <(awk '/^[A-Za-z]/ {print $1}' <<<"$block")  # continuation lines are indented
problems=0
problem() {
  echo "layout block: $*"
  problems=$((problems + 1))
}
for entry in "${listed[@]}"; do
  if [[ "$entry" == *"<"* ]]; then
    parent="${entry%%<*}"
    [[ -d "$parent" ]] || problem "names $entry, but $parent does not exist"
  elif [[ ! -e "$entry" ]]; then
    problem "names $entry, which does not exist"
  fi
done
is_listed() {  # a path, or one covered by a placeholder entry such as services/<name>/
  local path="$1" entry
  for entry in "${listed[@]}"; do
    [[ "$entry" == "$path" ]] && return 0
    if [[ "$entry" == *"<"* && "$path" == "${entry%%<*}"* ]]; then return 0; fi
  done
  return 1
}
required=()
while IFS= read -r dir; do required+=("$dir/"); done < <(find . -mindepth 1 -maxdepth 1 -type d -not -name '.*' -not -name 'build*' -not -name out | sed 's#^\./##' | sort)
for parent in common tools tests deploy services; do
  [[ -d "$parent" ]] || continue
  while IFS= read -r dir; do required+=("$dir/"); done < <(find "$parent" -mindepth 1 -maxdepth 1 -type d | sort)
done
while IFS= read -r page; do required+=("$page"); done < <(find docs -mindepth 1 -maxdepth 1 -name '*.md' | sort)
[[ -d docs/images ]] && required+=("docs/images/")
for path in "${required[@]}"; do
  if is_listed "$path"; then continue; fi
  # A top-level folder counts as named when an entry lies inside it (common/base/ names common/).
  if [[ "$path" != */*/* ]]; then
    covered=0
    for entry in "${listed[@]}"; do [[ "$entry" == "$path"* ]] && covered=1 && break; done
    ((covered)) && continue
  fi
  problem "does not name $path"
done
if ((problems > 0)); then
  echo "layout block: $problems difference(s) between docs/architecture.md and the tree"
  exit 1
fi
echo "layout block: ${#listed[@]} entries, all present, the tree's folders all named"
