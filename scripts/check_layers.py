#!/usr/bin/env python3
# This file is part of OpenCV project.
# It is subject to the license terms in the LICENSE file found in the top-level directory
# of this distribution and at http://opencv.org/license.html.
#
# Checks the map of the code in README.md against src/: every file belongs to a listed name, every
# #include "x.hpp" of src/ stays in its own layer or goes to a lower one, and the includes have no
# cycle. Exit status 1 with the offending files otherwise.
#
# Usage: scripts/check_layers.py
import os
import re
import sys

repo = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
readme = open(os.path.join(repo, 'README.md'), encoding='utf-8').read()
m = re.search(r'<!-- layers:.*?-->\s*```\n(.*?)```', readme, re.S)
if not m:
    sys.exit('check_layers: no layer table in README.md')
layer_of, order, current = {}, [], None
for line in m.group(1).splitlines():
    words = line.split()
    if not words:
        continue
    if not line.startswith(' '):
        current = words[0]
        order.append(current)
        words = words[1:]
    for name in words:
        if name in layer_of:
            sys.exit('check_layers: %s is listed twice' % name)
        layer_of[name] = order.index(current)


def stem(filename):
    return re.sub(r'\.(hpp|cpp|simd\.hpp|dispatch\.cpp|avx2\.cpp|avx512_skx\.cpp)$', '', filename)


errors = []
src = os.path.join(repo, 'src')
graph = {}
for f in sorted(os.listdir(src)):
    if not re.search(r'\.(hpp|cpp)$', f):
        continue
    name = stem(f)
    if name not in layer_of:
        errors.append('src/%s: %s is in no layer of README.md' % (f, name))
        continue
    includes = re.findall(r'#\s*include\s+"([^"/]+)"', open(os.path.join(src, f), encoding='utf-8').read())
    graph[f] = [i for i in includes if os.path.exists(os.path.join(src, i))]
    for i in graph[f]:
        target = stem(i)
        if target in layer_of and layer_of[target] > layer_of[name]:
            errors.append('src/%s (%s) includes %s (%s): an upward include'
                          % (f, order[layer_of[name]], i, order[layer_of[target]]))

# Cycles among the files (depth-first search).
state = {}


def visit(f, path):
    state[f] = 1
    for i in graph.get(f, []):
        if state.get(i) == 1:
            errors.append('include cycle: ' + ' -> '.join(path[path.index(i):] + [i]) if i in path
                          else 'include cycle through ' + i)
        elif state.get(i) is None:
            visit(i, path + [i])
    state[f] = 2


for f in graph:
    if state.get(f) is None:
        visit(f, [f])

for e in errors:
    print('check_layers: ' + e, file=sys.stderr)
sys.exit(1 if errors else 0)
