#!/usr/bin/env bash
# Builds granseg with sanitizers in its own build folder and runs the whole test suite under them.
# Any sanitizer report fails the run, also one from a `granseg` child process whose stderr a test
# swallowed: reports go to files in the build folder (log_path), which are checked at the end.
#
# Usage: scripts/sanitize.sh [address|thread] [BUILD_DIR]
#   address (default): AddressSanitizer + LeakSanitizer + UndefinedBehaviorSanitizer, GCC and
#                      libgomp (build-asan/).
#   thread:            ThreadSanitizer with clang and LLVM's libomp, whose libarcher tells TSan
#                      about OpenMP's barriers and tasks (build-tsan/). GCC's libgomp is not built
#                      with TSan, so its synchronisation is invisible and every parallel region
#                      would be reported as a race. Runs the threaded programs (test_dem,
#                      test_continuum) only.
# The build is RelWithDebInfo at -O1: fast enough for the suite, exact stack traces, and no
# -march (the Release-only instruction-set flags stay out of it).
set -euo pipefail
cd "$(dirname "$0")/.."
kind="${1:-address}"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
case "$kind" in
  address)
    build="${2:-build-asan}"
    flags="-O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=all"
    compilers=(-DCMAKE_C_COMPILER=gcc -DCMAKE_CXX_COMPILER=g++)
    ;;
  thread)
    build="${2:-build-tsan}"
    flags="-O1 -g -fno-omit-frame-pointer -fsanitize=thread"
    compilers=(-DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14)
    ;;
  *) echo "sanitize.sh: unknown sanitizer '$kind' (address or thread)" >&2; exit 2 ;;
esac
reports="$PWD/$build/sanitizer-reports"

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo "${compilers[@]}" "${launcher[@]}" \
      -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" \
      -DCMAKE_EXE_LINKER_FLAGS="${flags#-O1 -g }" >/dev/null
# ThreadSanitizer checks the threaded code: the OpenMP DEM (test_dem) and the parallel sweeps
# (test_continuum); the address build runs everything.
tsan_programs=(test_dem test_continuum)
if [[ "$kind" == thread ]]; then
  cmake --build "$build" -j"$(nproc)" --target granseg "${tsan_programs[@]}"
else
  # Every test program and the command they run (tests/CMakeLists.txt): the benchmarks are never
  # run by the suite.
  cmake --build "$build" -j"$(nproc)" --target granseg_tests
  # ctest must run exactly what was built: a program registered with ctest but not built by
  # granseg_tests shows as <program>_NOT_BUILT, one failing test among hundreds, easy to miss.
  listed=$(ctest --test-dir "$build" -N)
  if grep -q '_NOT_BUILT' <<<"$listed"; then
    echo "sanitize.sh: ctest lists test programs that granseg_tests does not build:" >&2
    grep -o '[A-Za-z0-9_]*_NOT_BUILT' <<<"$listed" | sort -u >&2
    exit 1
  fi
  if ! grep -Eq '^Total Tests: [1-9]' <<<"$listed"; then
    echo "sanitize.sh: ctest lists no test in $build" >&2
    exit 1
  fi
fi

rm -rf "$reports" && mkdir -p "$reports"
common="exitcode=86:log_path=$reports/report:print_stacktrace=1"
# allocator_may_return_null=1: a request beyond what can ever be allocated (HDF5 1.10.8 asks for
# 2^63 bytes when it decodes a damaged object header; a kept fuzz input feeds one) gets NULL, as
# from glibc, which HDF5 turns into a read error. granseg's own `new` then throws std::bad_alloc,
# which no test takes for an InputError.
export ASAN_OPTIONS="$common:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="$common:halt_on_error=1"
# HDF5's own leak on a damaged object header (a kept fuzz input feeds one), and why it is not
# granseg's: scripts/lsan.supp.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export TSAN_OPTIONS="$common:halt_on_error=1:second_deadlock_stack=1:ignore_noninstrumented_modules=1"
if [[ "$kind" == thread ]]; then
  export OMP_TOOL_LIBRARIES=/usr/lib/llvm-14/lib/libarcher.so
  export ARCHER_OPTIONS="verbose=0"
fi
status=0
if [[ "$kind" == thread ]]; then
  for program in "${tsan_programs[@]}"; do "$build/tests/$program" || status=$?; done
else
  ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 1200 || status=$?
fi

# With allocator_may_return_null ASan still writes one line per refused request ("WARNING:
# AddressSanitizer failed to allocate 0x... bytes") into the report file: that is the refusal
# above working, not a finding. A file holding nothing else is counted and removed; any other
# line in it still fails the run.
refusal='^==[0-9]+==WARNING: AddressSanitizer failed to allocate 0x[0-9a-f]+ bytes$'
for f in "$reports"/report*; do
  [[ -e "$f" ]] || continue
  if ! grep -qvE "$refusal" "$f"; then
    echo "sanitize.sh: $(wc -l < "$f") allocation request(s) beyond any size refused with NULL ($(basename "$f"))"
    rm "$f"
  fi
done
if compgen -G "$reports/report*" >/dev/null; then
  echo "sanitize.sh: sanitizer reports ($kind):" >&2
  for f in "$reports"/report*; do echo "== $f" >&2; cat "$f" >&2; done
  exit 1
fi
echo "sanitize.sh: no $kind-sanitizer report"
exit "$status"
