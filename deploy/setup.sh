#!/usr/bin/env bash
# Installs every Debian package SVR needs (deploy/packages.txt). Idempotent and
# non-interactive: when everything is present it changes nothing and needs no network.
# Fails loudly, naming the package, if one cannot be installed.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mapfile -t packages < <(sed -e 's/#.*//' -e 's/[[:space:]]*$//' "$here/packages.txt" | grep -v '^$')

missing=()
for package in "${packages[@]}"; do
  status="$(dpkg-query -W -f='${db:Status-Status}' "$package" 2>/dev/null || true)"
  [[ "$status" == "installed" ]] || missing+=("$package")
done

if ((${#missing[@]} == 0)); then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

if [[ $EUID -ne 0 ]]; then
  if command -v sudo >/dev/null; then
    exec sudo --preserve-env=DEBIAN_FRONTEND "$0" "$@"
  fi
  echo "setup: ${#missing[@]} packages missing (${missing[*]}) and not root; rerun as root" >&2
  exit 1
fi

export DEBIAN_FRONTEND=noninteractive
echo "setup: installing ${#missing[@]} packages: ${missing[*]}"
apt-get update -q
unavailable=()
for package in "${missing[@]}"; do
  candidate="$(apt-cache policy "$package" | awk '/Candidate:/ {print $2}')"
  [[ -n "$candidate" && "$candidate" != "(none)" ]] || unavailable+=("$package")
done
if ((${#unavailable[@]} > 0)); then
  echo "setup: not available from the configured Debian archives: ${unavailable[*]}" >&2
  exit 1
fi
apt-get install -y -q --no-install-recommends "${missing[@]}"

for package in "${missing[@]}"; do
  status="$(dpkg-query -W -f='${db:Status-Status}' "$package" 2>/dev/null || true)"
  if [[ "$status" != "installed" ]]; then
    echo "setup: $package did not install" >&2
    exit 1
  fi
done
echo "setup: done"
