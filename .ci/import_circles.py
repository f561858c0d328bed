#!/usr/bin/env python3
"""The module import graph inside each crate and its circles (strongly connected components).

An arrow m -> n means that file m names an item of file n: `use crate::n::x`, a path
`crate::n::x` or `super::x` in code, or an item that the crate root re-exports from n
(`use crate::{A, B}` with `pub use n::{A, ...}` in lib.rs). Use trees are expanded, and
comments and `#[cfg(test)] mod tests` are left out.

Usage: python3 .ci/import_circles.py [CRATES_DIR] [--allow NAME ...]
Exits 1 when a crate not named by --allow has a circle.
"""
import os
import re
import sys

args = sys.argv[1:]
allow = set()
if '--allow' in args:
    k = args.index('--allow')
    allow = set(args[k + 1:])
    args = args[:k]
root = args[0] if args else 'crates'


def module_name(src, path):
    parts = os.path.relpath(path, src)[:-3].split(os.sep)
    if parts[-1] in ('mod', 'lib'):
        parts = parts[:-1]
    return '::'.join(parts)


def code_of(path):
    text = open(path).read()
    # attributes may stand between the two, e.g. `#[allow(clippy::float_cmp)]`
    text = re.split(r'#\[cfg\(test\)\]\s*(?:#\[[^\]]*\]\s*)*mod tests', text)[0]
    return re.sub(r'//[^\n]*', '', text)


def use_paths(text):
    """Every path named by a `use` declaration, its tree expanded, as a list of segments."""
    out = []

    def expand(prefix, tree):
        if '{' not in tree:
            segs = [s for s in tree.split(' ')[0].split('::') if s]
            if segs:
                out.append(prefix + segs)
            return
        i = tree.index('{')
        head = [s for s in tree[:i].split('::') if s]
        body = tree[i + 1:tree.rindex('}')]
        parts, cur, depth = [], '', 0
        for ch in body:
            if ch == '{':
                depth += 1
            elif ch == '}':
                depth -= 1
            if ch == ',' and depth == 0:
                parts.append(cur)
                cur = ''
            else:
                cur += ch
        if cur:
            parts.append(cur)
        for p in parts:
            expand(prefix + head, p.strip())

    for m in re.finditer(r'\buse\s+([^;]+);', text):
        tree = re.sub(r'\s+', ' ', m.group(1)).strip()
        expand([], re.sub(r'\s*(::|\{|\}|,)\s*', r'\1', tree))
    return out


failed = False
for crate in sorted(os.listdir(root)):
    src = os.path.join(root, crate, 'src')
    if not os.path.isdir(src):
        continue
    files = {}
    for d, _, fs in os.walk(src):
        for f in fs:
            if f.endswith('.rs'):
                p = os.path.join(d, f)
                files[module_name(src, p)] = code_of(p)
    mods = set(files) - {''}
    tops = {m.split('::')[0] for m in mods}

    def longest_module(segs):
        for k in range(len(segs), 0, -1):
            c = '::'.join(segs[:k])
            if c in mods:
                return c
        return None

    # items the crate root re-exports, by name, and the module each comes from
    reexported = {}
    for segs in use_paths(files.get('', '')):
        if len(segs) >= 2 and segs[0] in tops:
            found = longest_module(segs[:-1])
            if found:
                reexported[segs[-1]] = found

    def resolve(here, segs):
        if not segs:
            return None
        if segs[0] == 'crate':
            segs = segs[1:]
        elif segs[0] == 'super':
            base = here.split('::')[:-1]
            segs = segs[1:]
            while segs and segs[0] == 'super':
                base, segs = base[:-1], segs[1:]
            segs = base + segs
        elif segs[0] == 'self':
            segs = here.split('::') + segs[1:]
        else:
            return None
        found = longest_module(segs)
        if found:
            return found
        if segs and segs[0] in reexported:
            return reexported[segs[0]]
        return None

    graph = {m: set() for m in mods}
    for m in mods:
        text = files[m]
        refs = use_paths(text)
        refs += [['crate'] + r.split('::') for r in re.findall(r'\bcrate::(\w+(?:::\w+)*)', text)]
        refs += [['super'] + r.split('::') for r in re.findall(r'(?<![:\w])super::(\w+(?:::\w+)*)', text)]
        for r in refs:
            n = resolve(m, r)
            if n and n != m and not m.startswith(n + '::') and not n.startswith(m + '::'):
                graph[m].add(n)

    index, low, stack, on, circles, counter = {}, {}, [], set(), [], [0]
    sys.setrecursionlimit(10000)

    def connect(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                circles.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            connect(v)
    arrows = sum(len(s) for s in graph.values())
    print(f"{crate}: {len(mods) + 1} files, {arrows} arrows, circles: {circles if circles else 'none'}")
    if circles and crate not in allow:
        failed = True
sys.exit(1 if failed else 0)
