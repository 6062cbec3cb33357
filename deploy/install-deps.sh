#!/usr/bin/env bash
# Installs the Debian 12 packages this project needs; does nothing when they are all present.
set -euo pipefail
pkgs=(build-essential cmake pkg-config cyclonedds-dev cyclonedds-tools libeigen3-dev libspdlog-dev
      catch2 libyaml-cpp-dev libcli11-dev libbenchmark-dev python3 python3-matplotlib python3-numpy
      clang-14 libclang-rt-14-dev nftables iproute2 ccache libzstd-dev zlib1g-dev chromium openssl
      rt-tests stress-ng linux-perf)  # the last three: bench/run.sh (cyclictest, a CPU load, profiles)
# The npm test peers need Node.js with npm. A machine that has them (Debian's nodejs + npm, or a
# repacked nodejs that carries npm) keeps its own; otherwise Debian's are installed.
command -v node > /dev/null && command -v npm > /dev/null || pkgs+=(nodejs npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
