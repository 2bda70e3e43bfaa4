#!/usr/bin/env bash
# Installs, from Debian's packages, exactly what torsobench's build and tests need.
# Idempotent: prints nothing and touches nothing when everything is already present.
set -euo pipefail

packages=(
  cmake g++ make ninja-build ccache pkg-config
  clang-format       # scripts/test.sh checks every C++ file against .clang-format
  libeigen3-dev
  libopencv-dev
  libdeflate-dev     # fast DEFLATE for the PNGs the generator writes
  libpcl-dev
  libcgal-dev
  libnanoflann-dev   # exact nearest-neighbour k-d tree for the distances
  libyaml-cpp-dev    # dataset and configuration files
  libcli11-dev       # the torsobench command line
  libfmt-dev         # formatted output and tables
  nlohmann-json3-dev # JSON records of runs
  libgtest-dev libgmock-dev
  libbenchmark-dev
  gnuplot-nox        # the report's figures (PNG, SVG, PDF)
  chromium           # headless: the annotation page's test and the report's check
)

# With arguments, those packages instead (scripts/check-report.sh asks for chromium this way
# when the build's packages were installed by hand).
if [ $# -gt 0 ]; then packages=("$@"); fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
    echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2
    exit 1
  fi
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
