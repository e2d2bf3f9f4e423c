#!/usr/bin/env bash
# The dependency-rule checker must pass a clean tree and name each kind of violation in a
# broken one (so the check on the real tree can fail). Usage: dependency_rule_selftest.sh CHECKER
set -euo pipefail
checker="$1"
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT

make_clean_tree() {
  local t="$1"
  mkdir -p "$t/services/alpha/core/include/svr/alpha" "$t/services/alpha/node" "$t/services/beta/core/include/svr/beta" \
           "$t/common/base/include/svr/base" "$t/tools" "$t/eval/src"
  echo '#pragma once' >"$t/services/alpha/core/include/svr/alpha/alpha.h"
  echo '#pragma once' >"$t/services/beta/core/include/svr/beta/beta.h"
  echo '#pragma once' >"$t/services/alpha/node/alpha_node.h"
  echo '#pragma once' >"$t/common/base/include/svr/base/base.h"
  printf '#include "svr/alpha/alpha.h"\n#include "svr/base/base.h"\n#include "alpha_node.h"\n' >"$t/services/alpha/node/alpha_node.cpp"
  printf '#include "svr/alpha/alpha.h"\n#include "svr/beta/beta.h"\n' >"$t/eval/src/harness.cpp"  # allowed: public core headers
  printf 'add_subdirectory(services)\nadd_subdirectory(common)\n' >"$t/CMakeLists.txt"
  printf 'add_subdirectory(alpha)\nadd_subdirectory(beta)\n' >"$t/services/CMakeLists.txt"
  printf 'add_subdirectory(core)\nadd_subdirectory(node)\n' >"$t/services/alpha/CMakeLists.txt"
  printf 'add_library(svr_alpha_core STATIC a.cpp)\n' >"$t/services/alpha/core/CMakeLists.txt"
  printf 'add_library(svr_alpha_node STATIC alpha_node.cpp)\ntarget_link_libraries(svr_alpha_node svr_alpha_core svr_base)\n' \
    >"$t/services/alpha/node/CMakeLists.txt"
  printf 'add_library(svr_beta_core STATIC b.cpp)\n' >"$t/services/beta/core/CMakeLists.txt"
}

expect_pass() {
  local out
  if ! out="$("$checker" "$1" 2>&1)"; then
    echo "FAIL: a clean tree was refused:"; echo "$out"; exit 1
  fi
}
expect_violation() {  # tree, what the message must contain
  local out rc=0
  out="$("$checker" "$1" 2>&1)" || rc=$?
  if [[ $rc -ne 1 ]]; then echo "FAIL: exit $rc, not 1, for a tree that breaks the rule ($2):"; echo "$out"; exit 1; fi
  if [[ "$out" != *"$2"* ]]; then echo "FAIL: no message containing '$2':"; echo "$out"; exit 1; fi
}

make_clean_tree "$scratch/clean"
expect_pass "$scratch/clean"

cp -r "$scratch/clean" "$scratch/cross"
echo '#include "svr/beta/beta.h"' >>"$scratch/cross/services/alpha/node/alpha_node.cpp"
expect_violation "$scratch/cross" 'alpha_node.cpp:4 includes "svr/beta/beta.h" of services/beta/'

cp -r "$scratch/clean" "$scratch/bare"
mkdir -p "$scratch/bare/services/beta/node" && echo '#pragma once' >"$scratch/bare/services/beta/node/beta_node.h"
echo '#include "beta_node.h"' >>"$scratch/bare/services/alpha/node/alpha_node.cpp"
expect_violation "$scratch/bare" 'includes "beta_node.h" of services/beta/'

cp -r "$scratch/clean" "$scratch/common"
echo '#include "svr/alpha/alpha.h"' >"$scratch/common/common/base/uses_service.cpp"
expect_violation "$scratch/common" 'common/base/uses_service.cpp:1 includes "svr/alpha/alpha.h" of services/alpha/ (common/ includes no service)'

cp -r "$scratch/clean" "$scratch/path"
echo '#include "../../services/alpha/node/alpha_node.h"' >"$scratch/path/tools/tool.cpp"
expect_violation "$scratch/path" 'tools/tool.cpp:1 includes "../../services/alpha/node/alpha_node.h", a path into services/'

cp -r "$scratch/clean" "$scratch/subdir"
echo 'add_subdirectory(${PROJECT_SOURCE_DIR}/services/alpha/core ${CMAKE_CURRENT_BINARY_DIR}/alpha)' >"$scratch/subdir/tools/CMakeLists.txt"
expect_violation "$scratch/subdir" "tools/CMakeLists.txt:1 adds '\${PROJECT_SOURCE_DIR}/services/alpha/core', a folder inside services/"

cp -r "$scratch/clean" "$scratch/partial"
echo 'add_subdirectory(alpha/core)' >>"$scratch/partial/services/CMakeLists.txt"
expect_violation "$scratch/partial" "services/CMakeLists.txt:3 adds 'alpha/core': only whole service folders belong here"

cp -r "$scratch/clean" "$scratch/link"
echo 'target_link_libraries(svr_alpha_node PRIVATE svr_beta_core)' >>"$scratch/link/services/alpha/node/CMakeLists.txt"
expect_violation "$scratch/link" 'services/alpha/node/CMakeLists.txt:3 links svr_beta_core of services/beta/'

rc=0
"$checker" >/dev/null 2>&1 || rc=$?
[[ $rc -eq 2 ]] || { echo "FAIL: no argument exited $rc, not 2"; exit 1; }
echo "dependency rule checker: 1 clean tree passed, 7 broken trees refused with the right message"
