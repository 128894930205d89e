#!/usr/bin/env bash
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# Runs doxygen on the module's public headers, doc/ and tutorials/ with every warning an error:
# an undocumented public symbol or parameter, a broken @ref or @cite, a malformed command.
# The settings that matter are those of OpenCV's doc build (its macros, bibliography, markdown
# pages), so what passes here also builds in OpenCV's `doxygen` target.
#
# Usage: scripts/check_docs.sh [output-dir]   (default: a temporary directory, removed after)
set -euo pipefail
repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

for tool in doxygen bibtex; do
  command -v "$tool" >/dev/null || { echo "check_docs: $tool not found (run scripts/setup.sh)" >&2; exit 1; }
done

if [ $# -ge 1 ]; then
  out=$1
  mkdir -p "$out"
else
  out=$(mktemp -d)
  trap 'rm -rf "$out"' EXIT
fi

# EXTRACT_ALL = NO makes doxygen warn about every undocumented symbol; links into the namespaces
# then need the namespaces documented, as OpenCV's core headers do for cv in the full doc build.
cat > "$out/namespaces.dox" <<EOF
/** @namespace cv
@brief OpenCV (documented by its core module in OpenCV's own doc build). */
/** @namespace cv::microdistort
@brief This module: see @ref microdistort. */
EOF

# OpenCV's wrapper macros expand to nothing for doxygen, as in OpenCV's doc/Doxyfile.in.
cat > "$out/Doxyfile" <<EOF
PROJECT_NAME           = microdistort
OUTPUT_DIRECTORY       = $out
INPUT                  = $out/namespaces.dox $repo/include $repo/doc $repo/tutorials
FILE_PATTERNS          = *.hpp *.markdown
RECURSIVE              = YES
EXAMPLE_PATH           = $repo
IMAGE_PATH             = $repo/doc $repo/tutorials
STRIP_FROM_PATH        = $repo
CITE_BIB_FILES         = $repo/doc/microdistort.bib
EXTRACT_ALL            = NO
HIDE_UNDOC_MEMBERS     = NO
WARN_IF_UNDOCUMENTED   = YES
WARN_IF_DOC_ERROR      = YES
WARN_NO_PARAMDOC       = YES
WARN_AS_ERROR          = FAIL_ON_WARNINGS
QUIET                  = YES
GENERATE_HTML          = YES
GENERATE_LATEX         = NO
HAVE_DOT               = NO
USE_MATHJAX            = YES
MARKDOWN_SUPPORT       = YES
AUTOLINK_SUPPORT       = YES
ENABLE_PREPROCESSING   = YES
MACRO_EXPANSION        = YES
EXPAND_ONLY_PREDEF     = NO
PREDEFINED             = __cplusplus=1 CV_DOXYGEN= CV_EXPORTS= CV_EXPORTS_W= \\
                         CV_EXPORTS_W_SIMPLE= CV_EXPORTS_AS(x)= CV_EXPORTS_W_MAP= \\
                         CV_IN_OUT= CV_OUT= CV_PROP= CV_PROP_RW= CV_WRAP= CV_WRAP_AS(x)= \\
                         CV_WRAP_DEFAULT(x)= CV_INLINE= CV_NORETURN=
EOF

cd "$out"
# Doxygen runs bibtex on its own style file and a copy of the .bib in its working directory;
# without a TeX installation (texmf.cnf) kpathsea does not look there unless told.
export BSTINPUTS=".:${BSTINPUTS:-}" BIBINPUTS=".:${BIBINPUTS:-}"
if doxygen Doxyfile; then
  echo "check_docs: doxygen reports no warning"
else
  echo "check_docs: FAILED (doxygen warnings above are errors)" >&2
  exit 1
fi
