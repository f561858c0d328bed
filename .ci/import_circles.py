#!/usr/bin/env python3
"""The module import graph inside each crate (`use crate::x`, `crate::x::y`, `super::x` in code,
comments and `#[cfg(test)] mod tests` aside) and its circles (strongly connected components).

Usage: python3 .ci/import_circles.py [CRATES_DIR] [--allow NAME ...]
Exits 1 when a crate not named by --allow has a circle.
"""
import os, re, sys
args = sys.argv[1:]
allow = set()
if '--allow' in args:
    k = args.index('--allow'); allow = set(args[k + 1:]); args = args[:k]
root = args[0] if args else 'crates'
failed = False
def modname(src, path):
    rel = os.path.relpath(path, src)[:-3]
    parts = rel.split(os.sep)
    if parts[-1] in ('mod', 'lib'): parts = parts[:-1]
    return '::'.join(parts)
for crate in sorted(os.listdir(root)):
    src = os.path.join(root, crate, 'src')
    if not os.path.isdir(src): continue
    mods = {}
    for d, _, fs in os.walk(src):
        for f in fs:
            if f.endswith('.rs'):
                p = os.path.join(d, f); mods[modname(src, p)] = p
    names = set(mods)
    g = {m: set() for m in mods}
    for m, p in mods.items():
        text = open(p).read()
        # strip test modules
        text = re.split(r'#\[cfg\(test\)\]\s*mod tests', text)[0]
        text = '\n'.join(l for l in text.split('\n') if not l.strip().startswith('//'))
        for u in re.findall(r'crate::((?:\w+::)*\w+)', text) + [ (m.rsplit('::',1)[0]+'::' if '::' in m else '') + x for x in re.findall(r'super::((?:\w+::)*\w+)', text)]:
            parts = u.split('::')
            # longest prefix that is a module
            best = None
            for k in range(len(parts), 0, -1):
                c = '::'.join(parts[:k])
                if c in names: best = c; break
            if best and best != m and best != '' and not m.startswith(best + '::') :
                g[m].add(best)
    # Tarjan SCC
    idx = {}; low = {}; st = []; on = set(); sccs = []; c = [0]
    sys.setrecursionlimit(10000)
    def sc(v):
        idx[v] = low[v] = c[0]; c[0] += 1; st.append(v); on.add(v)
        for w in g[v]:
            if w not in idx: sc(w); low[v] = min(low[v], low[w])
            elif w in on: low[v] = min(low[v], idx[w])
        if low[v] == idx[v]:
            comp = []
            while True:
                w = st.pop(); on.discard(w); comp.append(w)
                if w == v: break
            if len(comp) > 1: sccs.append(sorted(comp))
    for v in g:
        if v not in idx: sc(v)
    arrows = sum(len(s) for s in g.values())
    print(f"{crate}: {len(mods)} files, {arrows} arrows, circles: {sccs if sccs else 'none'}")
    if sccs and crate not in allow:
        failed = True
sys.exit(1 if failed else 0)
