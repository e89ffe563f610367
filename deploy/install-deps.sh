#!/usr/bin/env bash
# Installs the Debian 12 packages of deploy/debian-packages.txt that are missing
# (idempotent: present packages are skipped, nothing runs when all are there),
# then the pinned npm tools (buf) when package.json changed.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(dirname "$here")"

mapfile -t wanted < <(grep -v -e '^#' -e '^\s*$' "$here/debian-packages.txt")
missing=()
for p in "${wanted[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# Node.js and npm: any installation will do (the machine may have its own).
if ! command -v npm >/dev/null 2>&1; then missing+=(nodejs npm); fi

if ((${#missing[@]})); then
  echo "deps: installing ${#missing[@]} missing package(s): ${missing[*]}"
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "deps: all ${#wanted[@]} Debian packages present"
fi

# npm tools with exact pins (package-lock.json): buf for proto lint.
if [ -f "$root/package.json" ]; then
  stamp="$root/node_modules/.orchard-stamp"
  if [ ! -f "$stamp" ] || [ "$root/package-lock.json" -nt "$stamp" ]; then
    (cd "$root" && npm ci --no-audit --no-fund --loglevel=error)
    touch "$stamp"
  fi
fi
