#!/usr/bin/env bash
# libFuzzer over every parser of outside input, with AddressSanitizer and UndefinedBehaviorSanitizer:
# the JSON case reader, the closure file reader, the LAMMPS dump reader, the granseg HDF5 DEM reader
# and `--set` sweep specifications (targets: tests/fuzz/parser_targets.hpp, the same the test suite
# fuzzes deterministically). Builds the tree with clang-14 in build-fuzz/, makes the corpus from
# real input (cases/, and a tiny `granseg run` for a closure file, a DEM file and a LAMMPS dump),
# then runs each target for RUNS inputs (default 100000) with a fixed seed.
# A crash, leak, timeout, out-of-memory, an allocation of more than 512 MB or a sanitizer report
# leaves crash-*/leak-*/timeout-*/oom-* files in build-fuzz/fuzz-work/<parser>/ and fails the
# script; an input slower than 10 s leaves a slow-unit-* file there (counted, not a failure). The
# table at the end gives inputs per parser.
# FUZZ_WORK=folder puts the work (seeds, corpora, logs) elsewhere, so that two runs of different
# parsers can go on side by side; they then share the build, which each run brings up to date.
#
# Usage: bench/fuzz/run.sh [RUNS [PARSER...]]   e.g. `bench/fuzz/run.sh 2000` for a quick check,
#        `bench/fuzz/run.sh 100000 dem_h5` for one parser
set -euo pipefail
cd "$(dirname "$0")/../.."
runs="${1:-100000}"
build=build-fuzz
work="${FUZZ_WORK:-$PWD/$build/fuzz-work}"
flags="-O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang-14 -DCMAKE_CXX_COMPILER=clang++-14 \
      "${launcher[@]}" -DGRANSEG_FUZZ=ON \
      -DCMAKE_C_FLAGS_RELWITHDEBINFO="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="$flags" >/dev/null
targets=(case closure dump dem_h5 sweep_set)
(($# > 1)) && targets=("${@:2}")
cmake --build "$build" -j"$(nproc)" --target fuzz_make_dump "${targets[@]/#/fuzz_}"
# The tiny run that makes the closure, DEM file and dump seeds: the Release binary when there is
# one (GRANSEG=path overrides), else this build's.
granseg="${GRANSEG:-$PWD/build/granseg}"
if [[ ! -x "$granseg" ]]; then
  cmake --build "$build" -j"$(nproc)" --target granseg
  granseg="$PWD/$build/granseg"
fi

# Seeds: the real inputs.
rm -rf "$work" && mkdir -p "$work"
# allocator_may_return_null=1: a request beyond what can ever be allocated (over 1 TB; HDF5 1.10.8
# asks for 2^63 bytes when it decodes a damaged object header) gets NULL, as from glibc, which
# HDF5 turns into a read error, instead of ending the run. Big requests below that still end it
# (-malloc_limit_mb below), and granseg's own `new` then throws std::bad_alloc: a finding too.
export ASAN_OPTIONS="detect_leaks=1:print_stacktrace=1:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# HDF5's own leak on a damaged object header, and why it is not granseg's: scripts/lsan.supp.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
mkdir -p "$work/tiny"
cp bench/fuzz/tiny_case.json "$work/tiny/case.json"
(cd "$work/tiny" && "$granseg" run case.json -o report --threads 2 >run.log 2>&1)
for t in case closure dump dem_h5 sweep_set; do mkdir -p "$work/$t/seeds" "$work/$t/corpus"; done
find cases -name '*.json' -exec cp {} "$work/case/seeds/" \;
cp bench/dem/paper_cell_k1e4.json bench/fuzz/tiny_case.json "$work/case/seeds/"
cp "$work/tiny/report/closure.json" "$work/closure/seeds/"
cp "$work/tiny/report/dem.h5" "$work/dem_h5/seeds/"
"$build/bench/fuzz/fuzz_make_dump" "$work/tiny/report/dem.h5" "$work/dump/seeds/tiny.dump"
i=0
for s in "/continuum/segregation/0/S=0.05:0.2:16" "/continuum/diffusion/A=log:1e-3:1e-1:9" "/continuum/R=1.5,2" \
         "/continuum/R=2" "/continuum/grid/cells=20:80:4" "/continuum/segregation/0/S=-0.1,0,0.1"; do
  printf '%s' "$s" >"$work/sweep_set/seeds/$((i++))"
done

status=0
declare -A executed seconds findings slow
for t in "${targets[@]}"; do
  # Inputs up to the largest seed and a little more (the DEM file is ~270 kB, the closure 35 kB),
  # at least 4 kB: a max_len below a seed's size would cut every seed. No input of that size has
  # reason to allocate 512 MB at once (the readers size their arrays by what the file holds):
  # -malloc_limit_mb makes such an allocation a finding with its stack, not just a slow input.
  largest=$(find "$work/$t/seeds" -type f -printf '%s\n' | sort -n | tail -1)
  max_len=$(( largest + 1024 > 4096 ? largest + 1024 : 4096 ))
  start=$(date +%s)
  (cd "$work/$t" && "$OLDPWD/$build/bench/fuzz/fuzz_$t" corpus seeds -runs="$runs" -seed=1 -max_len="$max_len" -timeout=20 \
      -rss_limit_mb=4096 -malloc_limit_mb=512 -print_final_stats=1 -artifact_prefix="$work/$t/" >log.txt 2>&1) || status=1
  seconds[$t]=$(( $(date +%s) - start ))
  executed[$t]=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/$t/log.txt" | grep -o '[0-9]*$' || echo "?")
  findings[$t]=$(find "$work/$t" -maxdepth 1 \( -name 'crash-*' -o -name 'leak-*' -o -name 'timeout-*' -o -name 'oom-*' \) | wc -l)
  slow[$t]=$(find "$work/$t" -maxdepth 1 -name 'slow-unit-*' | wc -l)
  echo "fuzz_$t: ${executed[$t]} inputs in ${seconds[$t]} s, ${findings[$t]} finding(s), ${slow[$t]} slow input(s) (> 10 s)"
done
echo
echo "| parser | inputs | seconds | findings | slow inputs (> 10 s) |"
echo "| --- | --- | --- | --- | --- |"
for t in "${targets[@]}"; do echo "| $t | ${executed[$t]} | ${seconds[$t]} | ${findings[$t]} | ${slow[$t]} |"; done
exit "$status"
