#!/usr/bin/env bash
# The dependency rule of docs/architecture.md, checked on a source tree:
#   1. a file under services/<a>/ includes no header of services/<b>/ (by its svr/<prefix>/
#      path, by a bare name that only services/<b>/ has, or by a path naming services/);
#   2. nothing under common/ (or eval/, tools/, benchmarks/) includes a header by a path into
#      services/, and nothing under common/ includes a service's svr/<prefix>/ header at all;
#   3. no CMakeLists.txt outside services/ adds a subdirectory inside services/, and
#      services/CMakeLists.txt adds only whole service folders;
#   4. no service's CMakeLists links a library another service defines.
# Usage: check_dependency_rule.sh ROOT. Prints every violation; exits 1 if any, 2 on bad usage.
set -uo pipefail

if [[ $# -ne 1 || ! -d "$1" ]]; then
  echo "usage: $0 ROOT   (ROOT: a source tree with services/ and common/)" >&2
  exit 2
fi
root="$(cd "$1" && pwd)"
cd "$root" || exit 2
violations=0
violation() {
  echo "dependency rule: $*"
  violations=$((violations + 1))
}

services=()
if [[ -d services ]]; then
  while IFS= read -r dir; do services+=("$(basename "$dir")"); done < <(find services -mindepth 1 -maxdepth 1 -type d | sort)
fi

# svr/<prefix>/ include folders, and which service owns each.
declare -A owner_of_prefix
for service in "${services[@]}"; do
  while IFS= read -r dir; do
    owner_of_prefix["$(basename "$dir")"]="$service"
  done < <(find "services/$service" -type d -path '*/include/svr/*' -prune 2>/dev/null)
done

sources() { find "$@" -type f \( -name '*.h' -o -name '*.hpp' -o -name '*.cpp' -o -name '*.cc' \) 2>/dev/null | sort; }
# Prints "line<TAB>included path" for each quoted include of a file.
quoted_includes() { grep -n -E '^[[:space:]]*#[[:space:]]*include[[:space:]]*"[^"]+"' "$1" | sed -E 's/^([0-9]+):.*"([^"]+)".*/\1\t\2/'; }

# Rules 1 and 2.
for service in "${services[@]}"; do
  while IFS= read -r file; do
    while IFS=$'\t' read -r line path; do
      [[ -n "$path" ]] || continue
      if [[ "$path" == *services/* ]]; then
        violation "$file:$line includes \"$path\", a path into services/"
        continue
      fi
      if [[ "$path" == svr/*/* ]]; then
        prefix="${path#svr/}"
        prefix="${prefix%%/*}"
        owner="${owner_of_prefix[$prefix]:-}"
        if [[ -n "$owner" && "$owner" != "$service" ]]; then
          violation "$file:$line includes \"$path\" of services/$owner/"
        fi
        continue
      fi
      if [[ "$path" != */* ]]; then
        # A bare name: fine if this service has it; a violation if only another service does.
        [[ -n "$(find "services/$service" -name "$path" -print -quit)" ]] && continue
        for other in "${services[@]}"; do
          [[ "$other" == "$service" ]] && continue
          if [[ -n "$(find "services/$other" -name "$path" -print -quit)" ]]; then
            violation "$file:$line includes \"$path\" of services/$other/"
            break
          fi
        done
      fi
    done < <(quoted_includes "$file")
  done < <(sources "services/$service")
done

while IFS= read -r file; do
  while IFS=$'\t' read -r line path; do
    [[ -n "$path" ]] || continue
    if [[ "$path" == *services/* ]]; then
      violation "$file:$line includes \"$path\", a path into services/"
    elif [[ "$file" == common/* && "$path" == svr/*/* ]]; then
      prefix="${path#svr/}"
      prefix="${prefix%%/*}"
      owner="${owner_of_prefix[$prefix]:-}"
      [[ -n "$owner" ]] && violation "$file:$line includes \"$path\" of services/$owner/ (common/ includes no service)"
    fi
  done < <(quoted_includes "$file")
done < <(sources common eval tools benchmarks)

# Rule 3.
while IFS= read -r cmake; do
  while IFS= read -r hit; do
    line="${hit%%:*}"
    text="${hit#*:}"
    arg="$(sed -E 's/.*add_subdirectory[[:space:]]*\([[:space:]]*"?([^ ")]+).*/\1/' <<<"$text")"
    case "$cmake" in
      services/CMakeLists.txt)
        if [[ "$arg" == */* ]]; then violation "$cmake:$line adds '$arg': only whole service folders belong here"; fi ;;
      services/*) ;;  # a service's own subfolders
      *)
        if [[ "$arg" == *services/* ]]; then violation "$cmake:$line adds '$arg', a folder inside services/"; fi ;;
    esac
  done < <(grep -n -E '^[[:space:]]*add_subdirectory[[:space:]]*\(' "$cmake" || true)
done < <(find . -name CMakeLists.txt -not -path './build*' -not -path './.git/*' | sed 's#^\./##' | sort)

# Rule 4: the libraries each service defines, and who else links them.
declare -A owner_of_library
for service in "${services[@]}"; do
  while IFS= read -r library; do
    owner_of_library["$library"]="$service"
  done < <(find "services/$service" -name CMakeLists.txt -exec sed -n -E 's/^[[:space:]]*add_library[[:space:]]*\([[:space:]]*([A-Za-z0-9_:]+).*/\1/p' {} + | sort -u)
done
for service in "${services[@]}"; do
  while IFS= read -r cmake; do
    for library in "${!owner_of_library[@]}"; do
      owner="${owner_of_library[$library]}"
      [[ "$owner" == "$service" ]] && continue
      while IFS= read -r hit; do
        violation "$cmake:${hit%%:*} links $library of services/$owner/"
      done < <(grep -n -E "(^|[^A-Za-z0-9_])${library}([^A-Za-z0-9_]|$)" "$cmake" | grep -v -E '^[0-9]+:[[:space:]]*#' || true)
    done
  done < <(find "services/$service" -name CMakeLists.txt | sort)
done

if ((violations > 0)); then
  echo "dependency rule: $violations violation(s) in $root"
  exit 1
fi
echo "dependency rule: holds in $root (${#services[@]} services)"
