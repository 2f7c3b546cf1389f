#!/usr/bin/env bash
# A full disk during a DEM run (issue 15, section 4): the run's output folder is a small tmpfs
# (needs root), so a checkpoint or the output fills it. Expected: one clear message, exit 3, no
# file under the output name, no partial file left, and the last checkpoint written before the
# disk filled still opens and resumes (elsewhere).
#
#   bench/dem/full_disk.sh [BUILD_DIR] [SIZE]      (defaults: <repo>/build, 600k)
source "$(dirname "${BASH_SOURCE[0]}")/bench_paths.sh"  # strict mode; here, root, build
size="${2:-600k}"
granseg="$build/granseg"
mnt="$(mktemp -d /tmp/granseg_full_disk.XXXXXX)"
mount -t tmpfs -o size="$size" tmpfs "$mnt"
trap 'umount "$mnt"; rmdir "$mnt"' EXIT
set +e
"$granseg" dem "$here/crash_case.json" -o "$mnt/out.h5" > "$mnt.log" 2>&1
code=$?
set -e
echo "exit code: $code"
echo "message:"; grep -v '^t \|^granseg dem: settl' "$mnt.log" | tail -3
echo "files left on the full disk:"; ls -la "$mnt"
status=0
[[ $code -eq 3 ]] || { echo "FAIL: expected exit 3"; status=1; }
[[ ! -e "$mnt/out.h5" ]] || { echo "FAIL: a file under the output name"; status=1; }
if ls -a "$mnt" | grep -q partial; then echo "FAIL: partial files left"; status=1; fi
if [[ -e "$mnt/out.h5.checkpoint.h5" ]]; then
  work="$(mktemp -d)"
  cp "$mnt/out.h5.checkpoint.h5" "$work/"
  if "$granseg" dem "$here/crash_case.json" -o "$work/resumed.h5" --resume "$work/out.h5.checkpoint.h5" > "$work/log" 2>&1; then
    echo "the last checkpoint resumes to the end: ok"
  else
    echo "FAIL: the last checkpoint does not resume"; tail -2 "$work/log"; status=1
  fi
  rm -rf "$work"
fi
rm -f "$mnt.log"
exit $status
