#!/usr/bin/env bash
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# Fuzzes GenericDistortion::read() with libFuzzer (fuzz/fuzz_read_model.cpp): builds build-fuzz/
# with clang-14 (MD_BUILD_FUZZERS: ASan + UBSan + coverage, tests, perf and samples off), copies
# the seed corpus fuzz/corpus/ into build-fuzz/fuzz-corpus/ (the repository's corpus is never
# written) and fuzzes with the dictionary fuzz/model.dict. Exit status non-zero on any crash,
# leak, timeout, out-of-memory or sanitizer report; the reproducer goes to
# build-fuzz/fuzz-artifacts/ (printed on failure). A timeout inside OpenCV's own parser is reported
# and fuzzing goes on (below).
# Arguments: [seconds] total fuzzing time, default 60.
# Environment: MD_JOBS (parallel build jobs, default: number of CPUs),
#   MD_FUZZ_TIMEOUT (seconds one input may take, default 10),
#   MD_FUZZ_STRICT=1 (checks beyond the documented contract, see fuzz/fuzz_read_model.cpp),
#   MD_FUZZ_SEED (libFuzzer's -seed; default 0, a new random seed each run; a fixed seed S
#   continues with S+1, S+2, ... after a parser hang).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
seconds=${1:-60}
jobs=${MD_JOBS:-$(nproc)}
timeout=${MD_FUZZ_TIMEOUT:-10}
seed=${MD_FUZZ_SEED:-0}
build="$repo/build-fuzz"
case "$seconds" in ''|*[!0-9]*) echo "run_fuzz: seconds must be a whole number, got '$seconds'" >&2; exit 2;; esac

bash "$repo/scripts/setup.sh"   # clang-14 and libclang-rt-14-dev among the rest

generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi
# A tree configured before keeps its generator (and its compiler: CMake ignores CXX then).
if [ -f "$build/CMakeCache.txt" ]; then generator=(); fi

echo "==== libFuzzer build (clang-14, ASan + UBSan): $build"
CXX=clang++-14 CC=clang-14 cmake -S "$repo" -B "$build" "${generator[@]}" \
  -DMD_BUILD_FUZZERS=ON -DMD_BUILD_TESTS=OFF -DMD_BUILD_PERF_TESTS=OFF -DMD_BUILD_EXAMPLES=OFF
# Only the fuzzer: the benchmarks are configured in every tree but not needed here.
cmake --build "$build" -j "$jobs" --target microdistort_fuzz_read_model

corpus="$build/fuzz-corpus"
artifacts="$build/fuzz-artifacts"
mkdir -p "$corpus" "$artifacts"
cp "$repo"/fuzz/corpus/* "$corpus"/   # what earlier runs found stays beside the seeds
log="$build/fuzz-read-model.log"

# A timeout whose stack lies in libopencv_core's own parser (cv::FileStorage::Impl::open, below the
# fuzz target and with no frame of ours) is a hang of OpenCV 4.6 that the target's skip rules do
# not know yet: reported, with its reproducer, and the run goes on with the next seed for the time
# left. Any other timeout is a finding: one in a frame of microdistort, and one parsing what save()
# wrote (roundTrip), since a model file we write must load.
externalHang()
{
    awk '/ERROR: libFuzzer: timeout/ { inStack = 1; next }
         inStack && /LLVMFuzzerTestOneInput/ { exit }
         inStack && /microdistort::|libopencv_microdistort|roundTrip/ { ours = 1 }
         inStack && /cv::FileStorage::Impl::open/ { parser = 1 }
         END { exit !(parser && !ours) }' "$1"
}

echo "==== fuzzing GenericDistortion::read() for ${seconds} s (corpus $corpus, log $log)"
start=$(date +%s)
left=$seconds
round=0
external=0
while :; do
  fuzz_rc=0
  # The first report ends the run with a reproducer; leaks count (LeakSanitizer, after every input
  # that allocates more than it frees).
  ASAN_OPTIONS="halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:${ASAN_OPTIONS:-}" \
  UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}" \
    "$build/bin/microdistort_fuzz_read_model" "$corpus" \
      -max_total_time="$left" -seed="$((seed == 0 ? 0 : seed + round))" -timeout="$timeout" \
      -rss_limit_mb=2048 -max_len=65536 -dict="$repo/fuzz/model.dict" -artifact_prefix="$artifacts/" \
      -print_final_stats=1 2>&1 | tee "$log" || fuzz_rc=$?
  if [ "$fuzz_rc" -eq 0 ] || ! externalHang "$log"; then break; fi
  external=$((external + 1))
  cp "$log" "$build/fuzz-external-hang-$external.log"
  input=$(grep -o 'Test unit written to .*' "$log" | cut -d' ' -f5-)
  echo "==== run_fuzz: a hang inside OpenCV's own FileStorage parser, not in microdistort (stack in"
  echo "     $build/fuzz-external-hang-$external.log; input: $input)"
  # Bounded, so that a parser that hangs on most inputs still ends the step as a failure.
  if [ "$external" -ge 5 ]; then break; fi
  # At least a second more (-max_total_time=0 would not end), so that the last log is a round's own.
  left=$((seconds - ($(date +%s) - start)))
  left=$((left > 1 ? left : 1))
  round=$((round + 1))
  echo "==== run_fuzz: going on with the next seed for the ${left} s left"
done

if [ "$fuzz_rc" -ne 0 ] || grep -qE '^(==[0-9]+==ERROR|SUMMARY: |.*runtime error: )' "$log"; then
  echo "==== run_fuzz: FAILED (exit code $fuzz_rc); reproducer(s):"
  grep -E 'Test unit written to|artifact_prefix' "$log" || ls -l "$artifacts"
  echo "     rerun one: $build/bin/microdistort_fuzz_read_model <file> (ASAN_OPTIONS=fast_unwind_on_malloc=0 for"
  echo "     allocation stacks through libopencv_core); minimise: add -minimize_crash=1 -runs=10000"
  exit 1
fi
if [ "$external" -gt 0 ]; then
  echo "==== run_fuzz: no finding in microdistort in ${seconds} s; $external hang(s) inside OpenCV's parser, above"
else
  echo "==== run_fuzz: no finding in ${seconds} s"
fi
