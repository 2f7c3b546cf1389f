#!/usr/bin/env bash
# Installs the Debian 12 packages granseg needs, skipping those already present (idempotent).
# Usage: scripts/install-deps.sh [--with-tests] [--with-bench]
#   --with-tests adds Debian's LAMMPS (lmp): the test suite runs the exported decks in it; and
#   clang-format, which the test command checks the sources with;
#   --with-bench adds SciPy and LAMMPS for bench/.
set -euo pipefail
packages=(build-essential cmake git pkg-config
          libsundials-dev libeigen3-dev libgsl-dev libhdf5-dev nlohmann-json3-dev
          googletest libgtest-dev libcli11-dev
          python3-matplotlib python3-h5py python3-numpy)
# clang-14 and its runtimes: the sanitizer pass of the tests (scripts/sanitize.sh) and libFuzzer (bench/fuzz).
sanitizers=(clang-14 libclang-rt-14-dev libomp-14-dev)
for option in "$@"; do
  case "$option" in
    --with-tests) packages+=(lammps clang-format "${sanitizers[@]}") ;;
    --with-bench) packages+=(python3-scipy lammps "${sanitizers[@]}") ;;
    *) echo "install-deps: unknown option $option (--with-tests, --with-bench)" >&2; exit 2 ;;
  esac
done
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
[[ $(id -u) -ne 0 ]] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
