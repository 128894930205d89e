#!/usr/bin/env bash
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# Builds this module inside an OpenCV 4.6.0 source build (Debian bookworm's source package) and
# runs its C++ accuracy tests, a short perf run and the Python tests against the fresh cv2, then
# checks the reference documentation with doxygen (scripts/check_docs.sh).
#
# Usage: scripts/verify_intree.sh [--deps-only]
#   --deps-only  stop after building OpenCV's modules the targets depend on (warms the caches
#                while the module sources are not ready yet).
#
# Environment (all optional):
#   MD_CACHE_DIR          root of the caches, default /var/cache/microdistort
#   MD_OPENCV_SRC_CACHE   where the Debian sources are unpacked, default $MD_CACHE_DIR/opencv-src
#   MD_INTREE_BUILD_DIR   OpenCV build directory, default $MD_CACHE_DIR/build-intree
#   MD_CCACHE_DIR         ccache directory, default $MD_CACHE_DIR/ccache
#   MD_JOBS               parallel build jobs, default 2
#   MD_PERF_FILTER        gtest filter for the perf smoke run, default: all perf tests but the
#                         5 000 and 20 000 node fits (as the standalone CTest smoke run)
#
# Idempotent: a second run reuses the sources, the build directory and ccache; CMake is re-run
# only when the module's file list or the options change (OpenCV globs sources at configure time).
set -euo pipefail

# The whole body is one compound command: bash parses it completely before running, so editing
# this file during a (long) run cannot derail that run.
{
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cache_dir=${MD_CACHE_DIR:-/var/cache/microdistort}
src_cache=${MD_OPENCV_SRC_CACHE:-$cache_dir/opencv-src}
build_dir=${MD_INTREE_BUILD_DIR:-$cache_dir/build-intree}
ccache_dir=${MD_CCACHE_DIR:-$cache_dir/ccache}
jobs=${MD_JOBS:-2}
python=/usr/bin/python3   # the default python3 may be a pyenv build without numpy
opencv_version=4.6.0

deps_only=0
case "${1:-}" in
  "") ;;
  --deps-only) deps_only=1 ;;
  *) echo "usage: $0 [--deps-only]" >&2; exit 2 ;;
esac

# ---- phase timing ------------------------------------------------------------------------------
phase_names=()
phase_secs=()
phase_status=()
failed_tests=()
script_start=$(date +%s.%N)
current_phase=""
phase_start=0

begin_phase() {
  current_phase=$1
  phase_start=$(date +%s.%N)
  echo "==== [$current_phase] $(date +%T)"
}

end_phase() {   # [status]
  local now
  now=$(date +%s.%N)
  phase_names+=("$current_phase")
  phase_secs+=("$(awk -v a="$phase_start" -v b="$now" 'BEGIN { printf "%.1f", b - a }')")
  phase_status+=("${1:-ok}")
  current_phase=""
}

print_times() {
  local rc=$? i now
  now=$(date +%s.%N)
  [ -n "$current_phase" ] && end_phase FAILED
  echo "==== wall times"
  for i in "${!phase_names[@]}"; do
    printf '  %-14s %8s s  %s\n' "${phase_names[$i]}" "${phase_secs[$i]}" "${phase_status[$i]}"
  done
  printf '  %-14s %8s s\n' total "$(awk -v a="$script_start" -v b="$now" 'BEGIN { printf "%.1f", b - a }')"
  if [ "$rc" -eq 0 ]; then echo "verify_intree: OK"; else echo "verify_intree: FAILED (exit $rc)"; fi
}
trap print_times EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# Test phases all run (each failure is reported), the script fails at the end if any did.
test_phase() {   # name command...
  local name=$1
  shift
  begin_phase "$name"
  if "$@"; then
    end_phase ok
  else
    end_phase FAILED
    failed_tests+=("$name")
  fi
}

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# ---- 1. packages -------------------------------------------------------------------------------
begin_phase packages
# scripts/setup.sh's list covers the build; these are what this script itself relies on.
packages=(dpkg-dev xz-utils ccache cmake ninja-build build-essential pkg-config
          libeigen3-dev python3-dev python3-numpy doxygen texlive-binaries
          zlib1g-dev libpng-dev libjpeg-dev libtiff-dev libwebp-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing ${missing[*]}"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
end_phase

# ---- 2. OpenCV sources from Debian's source package --------------------------------------------
begin_phase sources

have_deb_src() {
  grep -qsE '^[[:space:]]*deb-src[[:space:]]' /etc/apt/sources.list /etc/apt/sources.list.d/*.list && return 0
  grep -qsE '^[[:space:]]*Types:.*\bdeb-src\b' /etc/apt/sources.list.d/*.sources && return 0
  return 1
}

# Mirrors every enabled Debian "deb" entry (deb822 stanzas and one-line entries) as "deb-src".
add_deb_src() {
  local out=/etc/apt/sources.list.d/microdistort-deb-src.sources tmp
  tmp=$(mktemp)
  {
    echo "# Added by microdistort scripts/verify_intree.sh: Debian source indices for 'apt-get source'."
    local f
    for f in /etc/apt/sources.list.d/*.sources; do
      [ -f "$f" ] || continue
      # Keep only stanzas whose URIs point at Debian, turning "Types: deb" into "Types: deb-src".
      awk 'function flush() {
             if (is_deb && is_debian) printf "%s\n", stanza
             stanza = ""; is_deb = 0; is_debian = 0
           }
           /^[[:space:]]*$/ { flush(); next }
           /^#/ { next }
           /^Types:/ { if ($0 ~ /[[:space:]]deb([[:space:]]|$)/) is_deb = 1; $0 = "Types: deb-src" }
           /^URIs:/ && /debian\.org/ { is_debian = 1 }
           { stanza = stanza $0 "\n" }
           END { flush() }' "$f"
    done
    for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
      [ -f "$f" ] || continue
      sed -nE 's/^[[:space:]]*deb[[:space:]]+(.*debian\.org.*)$/deb-src \1/p' "$f"
    done
  } > "$tmp"
  if ! grep -qE '^(Types: deb-src|deb-src )' "$tmp"; then
    rm -f "$tmp"
    echo "no Debian deb entry found under /etc/apt to mirror as deb-src" >&2
    return 1
  fi
  # Stanzas from .list lines are one-line format: split them into a .list file.
  if grep -q '^deb-src ' "$tmp"; then
    grep '^deb-src ' "$tmp" | $SUDO tee /etc/apt/sources.list.d/microdistort-deb-src.list >/dev/null
    sed -i '/^deb-src /d' "$tmp"
  fi
  if grep -q '^Types: deb-src' "$tmp"; then
    $SUDO install -m 0644 "$tmp" "$out"
  fi
  rm -f "$tmp"
  echo "added deb-src entries:"
  cat /etc/apt/sources.list.d/microdistort-deb-src.* 2>/dev/null | sed 's/^/  /'
}

find_src_dir() {
  local d
  for d in "$src_cache"/opencv-"$opencv_version"*/; do
    [ -f "$d/.md-unpacked" ] && { echo "${d%/}"; return 0; }
  done
  return 1
}

if ! src_dir=$(find_src_dir); then
  if ! have_deb_src; then
    add_deb_src
  fi
  deb_version() { apt-cache showsrc opencv 2>/dev/null | awk -v v="$opencv_version" '$1 == "Version:" && index($2, v) == 1 && !found { print $2; found = 1 }'; }
  [ -n "$(deb_version)" ] || $SUDO apt-get update -qq
  deb_ver=$(deb_version)
  [ -n "$deb_ver" ] || { echo "apt has no opencv $opencv_version source package (apt-cache showsrc opencv)" >&2; exit 1; }
  mkdir -p "$src_cache"
  # Remove leftovers of an interrupted unpack (no stamp), keep the downloaded files.
  find "$src_cache" -mindepth 1 -maxdepth 1 -type d -name "opencv-$opencv_version*" -exec rm -rf {} +
  (cd "$src_cache" && apt-get source -q "opencv=$deb_ver")
  src_dir=$(find "$src_cache" -mindepth 1 -maxdepth 1 -type d -name "opencv-$opencv_version*" | head -n 1)
  [ -n "$src_dir" ] && [ -f "$src_dir/CMakeLists.txt" ] || { echo "apt-get source did not unpack OpenCV" >&2; exit 1; }
  touch "$src_dir/.md-unpacked"
fi
found_version=$(sed -nE 's/^#define CV_VERSION_(MAJOR|MINOR|REVISION)[[:space:]]+([0-9]+).*/\2/p' \
                "$src_dir/modules/core/include/opencv2/core/version.hpp" | paste -sd.)
[ "$found_version" = "$opencv_version" ] || { echo "$src_dir is OpenCV '$found_version', not $opencv_version" >&2; exit 1; }
echo "OpenCV sources: $src_dir"
end_phase

# ---- 3. configure --------------------------------------------------------------------------------
begin_phase configure
mkdir -p "$build_dir" "$ccache_dir"
# base_dir: paths below the cache root are hashed relative to the build directory, so a new
# build directory next to the old one (default layout) still hits the cache.
export CCACHE_DIR=$ccache_dir CCACHE_BASEDIR=$cache_dir
ccache --max-size=5G >/dev/null

# python_bindings_generator: opencv_python3 requires it; python_tests: writes the list of test
# folders (ours: misc/python/test) that modules/python/test/test.py reads.
build_list=core,imgproc,calib3d,features2d,flann,imgcodecs,videoio,highgui,ts,python_bindings_generator,python_tests,python3
extra_modules=$repo
if [ "$deps_only" -eq 1 ]; then
  # The module may not configure yet (no sources); everything else is configured identically.
  extra_modules=""
else
  build_list+=,microdistort
fi

# The launcher carries the ccache settings so that a plain "ninja" in the build directory uses them.
launcher="/usr/bin/env;CCACHE_DIR=$ccache_dir;CCACHE_BASEDIR=$cache_dir;ccache"
cmake_args=(
  -G Ninja
  -DCMAKE_BUILD_TYPE=Release
  -DCMAKE_C_COMPILER_LAUNCHER="$launcher"
  -DCMAKE_CXX_COMPILER_LAUNCHER="$launcher"
  -DENABLE_CCACHE=OFF                    # OpenCV's own ccache hook; the launcher above does it
  -DENABLE_PRECOMPILED_HEADERS=OFF       # OpenCV's default off MSVC; PCH would defeat ccache
  -DOPENCV_EXTRA_MODULES_PATH="$extra_modules"
  -DBUILD_LIST="$build_list"
  -DBUILD_TESTS=ON -DBUILD_PERF_TESTS=ON
  -DBUILD_EXAMPLES=OFF -DBUILD_DOCS=OFF -DBUILD_opencv_apps=OFF -DBUILD_JAVA=OFF
  -DBUILD_opencv_python2=OFF -DBUILD_opencv_python3=ON
  -DPYTHON3_EXECUTABLE="$python"
  -DPYTHON_DEFAULT_EXECUTABLE="$python"
  # Debian's tarball has most of 3rdparty/ removed: system libraries or nothing.
  -DBUILD_ZLIB=OFF -DBUILD_PNG=OFF -DBUILD_JPEG=OFF -DBUILD_TIFF=OFF -DBUILD_WEBP=OFF
  -DBUILD_OPENJPEG=OFF -DBUILD_JASPER=OFF -DBUILD_OPENEXR=OFF -DBUILD_PROTOBUF=OFF
  -DBUILD_TBB=OFF -DBUILD_IPP_IW=OFF -DBUILD_ITT=OFF
  -DWITH_IPP=OFF -DWITH_ITT=OFF -DWITH_QUIRC=OFF -DWITH_ADE=OFF -DWITH_PROTOBUF=OFF
  -DWITH_OPENCL=OFF -DWITH_CUDA=OFF -DWITH_TBB=OFF -DWITH_OPENMP=OFF -DWITH_LAPACK=OFF
  -DWITH_EIGEN=ON
  -DWITH_JPEG=ON -DWITH_PNG=ON -DWITH_TIFF=ON -DWITH_WEBP=ON
  -DWITH_OPENJPEG=OFF -DWITH_JASPER=OFF -DWITH_OPENEXR=OFF -DWITH_IMGCODEC_HDR=ON
  # No GUI or video backends: the tests are headless.
  -DWITH_GTK=OFF -DWITH_QT=OFF -DWITH_OPENGL=OFF -DWITH_VTK=OFF
  -DWITH_FFMPEG=OFF -DWITH_GSTREAMER=OFF -DWITH_V4L=OFF -DWITH_1394=OFF -DWITH_VA=OFF
  -DWITH_VA_INTEL=OFF -DWITH_GPHOTO2=OFF -DWITH_AVFOUNDATION=OFF -DWITH_OPENVX=OFF
  -DWITH_VULKAN=OFF -DWITH_GDAL=OFF -DWITH_GDCM=OFF -DWITH_OPENNI2=OFF -DWITH_PVAPI=OFF
  -DOPENCV_GENERATE_PKGCONFIG=OFF
  -DCMAKE_INSTALL_PREFIX="$build_dir/install"
)

# OpenCV globs module sources at configure time: re-run CMake when the module's file list or the
# options change. Content changes of CMakeLists.txt are picked up by ninja itself.
stamp_file=$build_dir/.md-configure-stamp
stamp=$( { printf '%s\n' "$src_dir" "${cmake_args[@]}";
           (cd "$repo" && find . -path ./.git -prune -o -type f -print | LC_ALL=C sort); } | sha256sum | cut -d' ' -f1)
if [ -f "$build_dir/CMakeCache.txt" ] && [ -f "$build_dir/build.ninja" ] \
   && [ "$(cat "$stamp_file" 2>/dev/null)" = "$stamp" ]; then
  echo "configuration up to date"
else
  rm -f "$stamp_file"
  cmake -S "$src_dir" -B "$build_dir" "${cmake_args[@]}" > "$build_dir/configure.log" 2>&1 \
    || { tail -n 60 "$build_dir/configure.log"; echo "configure failed, see $build_dir/configure.log" >&2; exit 1; }
  # Summary lines that show whether the module and its Python bindings made it in.
  sed -n '/OpenCV modules:/,/Applications:/p' "$build_dir/configure.log" | grep -E 'To be built|Disabled|Unavailable' || true
  grep -F microdistort "$build_dir/configure.log" | grep -vF "$cache_dir" \
    | grep -vE 'To be built|Using whitelist|Location \(extra\)' || true
  echo "$stamp" > "$stamp_file"
fi
end_phase

# ---- 4. build ------------------------------------------------------------------------------------
begin_phase build
if [ "$deps_only" -eq 1 ]; then
  # Everything the module's targets need from OpenCV.
  targets=(opencv_core opencv_imgproc opencv_flann opencv_features2d opencv_calib3d
           opencv_imgcodecs opencv_videoio opencv_highgui opencv_ts)
else
  targets=(opencv_microdistort opencv_test_microdistort opencv_perf_microdistort opencv_python3)
fi
for t in "${targets[@]}"; do
  ninja -C "$build_dir" -t query "$t" >/dev/null 2>&1 \
    || { echo "target $t does not exist in $build_dir (module disabled? see configure.log)" >&2; exit 1; }
done
ccache --zero-stats >/dev/null   # so that the statistics below are this build's
cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"
ccache --show-stats 2>/dev/null | grep -E '^ *(Hits|Misses):' | sed 's/^ */  ccache /' || true
end_phase

if [ "$deps_only" -eq 1 ]; then
  exit 0
fi

# ---- 5. tests ------------------------------------------------------------------------------------
perf_smoke() {
  local args=(--perf_min_samples=1 --perf_force_samples=1
              --gtest_filter="${MD_PERF_FILTER:--*FitAutomatic*/1:*FitAutomatic*/2}")
  "$build_dir/bin/opencv_perf_microdistort" "${args[@]}"
}

python_tests() {
  local rc=0
  export PYTHONPATH=$build_dir/python_loader${PYTHONPATH:+:$PYTHONPATH}
  # The bindings must come from this build and expose the generated names.
  "$python" - "$build_dir" <<'EOF' || rc=1
import os, sys
import cv2 as cv
build = os.path.realpath(sys.argv[1])
where = os.path.realpath(cv.__file__)
assert where.startswith(build + os.sep), "cv2 is not from %s: %s" % (build, where)
print("cv2", cv.__version__, "from", where)
model = cv.microdistort.GenericDistortion_create()
assert model is not None, "GenericDistortion_create() returned None"
params = cv.microdistort.GenericDistortion.Params()     # nested struct (pyopencv_microdistort.hpp)
assert cv.microdistort.GenericDistortion.create(params) is not None
assert cv.microdistort_GenericDistortion_Params is cv.microdistort.GenericDistortion.Params
print("cv.microdistort.GenericDistortion_create() ->", type(model).__name__)
EOF
  # OpenCV's runner: it reads opencv_python_tests.cfg (the test folders, ours included) from the
  # current directory and puts modules/python/test (tests_common) on sys.path.
  (cd "$build_dir" && OPENCV_PYTEST_FILTER=test_microdistort \
     "$python" "$src_dir/modules/python/test/test.py" --repo "$src_dir" -v) || rc=1
  return $rc
}

test_phase test_cpp "$build_dir/bin/opencv_test_microdistort"
test_phase perf_smoke perf_smoke
test_phase test_python python_tests
test_phase docs bash "$repo/scripts/check_docs.sh"

if [ ${#failed_tests[@]} -gt 0 ]; then
  echo "failed: ${failed_tests[*]}" >&2
  exit 1
fi
exit 0
}
