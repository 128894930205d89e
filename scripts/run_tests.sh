#!/usr/bin/env bash
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# The test command: installs the dependencies, builds
#   - build/      Release, warnings as errors,
#   - build-asan/ Debug with AddressSanitizer + UBSan, warnings as errors,
# then runs ctest in build-asan/ (all but the consumer test, which only re-checks packaging), then
# 60 s of libFuzzer on GenericDistortion::read() (scripts/run_fuzz.sh, its own clang-14 tree
# build-fuzz/), and last ctest in build/ (accuracy tests, perf smoke run, install + downstream
# consumer), so the output ends with the Release ctest summary; before them, the reference
# documentation is checked with doxygen (scripts/check_docs.sh) and the layers of src/ against the
# README's map of the code (scripts/check_layers.py). Exit status non-zero if any of the four fails.
# Environment: MD_JOBS (parallel jobs, default: number of CPUs).
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
jobs=${MD_JOBS:-$(nproc)}

bash "$repo/scripts/setup.sh"

generator=()
if command -v ninja >/dev/null 2>&1; then generator=(-G Ninja); fi

# configure_build <dir> <cmake args...>: a fresh configure keeps the generator when the tree exists.
configure_build() {
  local dir=$1; shift
  if [ -f "$dir/CMakeCache.txt" ]; then
    cmake -S "$repo" -B "$dir" "$@"
  else
    cmake -S "$repo" -B "$dir" "${generator[@]}" "$@"
  fi
  cmake --build "$dir" -j "$jobs"
}

echo "==== Release build (warnings as errors): $repo/build"
configure_build "$repo/build" -DCMAKE_BUILD_TYPE=Release -DMD_WARNINGS_AS_ERRORS=ON -DMD_ENABLE_SANITIZERS=OFF

echo "==== Debug build with ASan + UBSan (warnings as errors): $repo/build-asan"
configure_build "$repo/build-asan" -DCMAKE_BUILD_TYPE=Debug -DMD_WARNINGS_AS_ERRORS=ON -DMD_ENABLE_SANITIZERS=ON

echo "==== reference documentation (doxygen, warnings as errors) and the map of the code (README)"
docs_rc=0
bash "$repo/scripts/check_docs.sh" || docs_rc=$?
python3 "$repo/scripts/check_layers.py" || docs_rc=$?

echo "==== ctest, ASan + UBSan build"
asan_rc=0
(cd "$repo/build-asan" && ctest --output-on-failure -j "$jobs" -E '^microdistort_consumer$') || asan_rc=$?
echo "==== ASan + UBSan ctest exit code: $asan_rc"

echo "==== libFuzzer, GenericDistortion::read() (60 s)"
fuzz_rc=0
# A fixed seed from the seed corpus: the same inputs in every run (a prefix of them on a slower
# machine), so the step's verdict belongs to the commit; long runs (README) draw new seeds.
MD_FUZZ_SEED=1 bash "$repo/scripts/run_fuzz.sh" 60 || fuzz_rc=$?
echo "==== libFuzzer exit code: $fuzz_rc"

# The Release run comes last so that the script ends with its ctest summary.
echo "==== ctest, Release build"
release_rc=0
(cd "$repo/build" && ctest --output-on-failure -j "$jobs") || release_rc=$?

if [ "$docs_rc" -ne 0 ] || [ "$asan_rc" -ne 0 ] || [ "$fuzz_rc" -ne 0 ] || [ "$release_rc" -ne 0 ]; then
  exit 1
fi
