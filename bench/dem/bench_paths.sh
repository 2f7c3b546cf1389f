# Sourced by the DEM benchmark scripts: strict mode, and the folders they all need.
#   here:  this folder (bench/dem); root: the source tree; build: $1, else <root>/build
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
build="${1:-$root/build}"
