#!/usr/bin/env python3
"""Measures the shape of camsim's source tree (docs/architecture.md, "Rules"):

- import loops between top-level modules (folders) and between sibling files of one folder
  (a folder's mod.rs is the folder itself, so a child using its parent's items is no loop);
- upward imports: library code that uses the command line (`crate::cli`);
- files over 600 lines of code (non-blank, non-comment lines, tests included);
- functions over 150 lines (from `fn` to its closing brace).

Usage: scripts/architecture_stats.py [SRC]   (default: src)
"""

import os
import re
import sys
from collections import defaultdict

SRC = sys.argv[1] if len(sys.argv) > 1 else "src"


def module_files():
    files = {}
    for root, _, names in os.walk(SRC):
        for n in names:
            if not n.endswith(".rs"):
                continue
            rel = os.path.relpath(os.path.join(root, n), SRC)
            parts = rel[:-3].split(os.sep)
            if parts[-1] == "mod":
                parts = parts[:-1]
            if parts in (["lib"], ["main"]):
                parts = []
            files[tuple(parts)] = os.path.join(SRC, rel)
    return files


def strip_comments(text):
    text = re.sub(r"/\*.*?\*/", "", text, flags=re.S)
    return "\n".join(re.sub(r"//.*", "", l) for l in text.splitlines())


def expand_use(tree):
    """'a::{b, c::{d, e}}' -> ['a::b', 'a::c::d', 'a::c::e']"""
    tree = tree.strip()
    depth = 0
    for i, ch in enumerate(tree):
        if ch == "{":
            if depth == 0:
                prefix = tree[:i]
                inner = tree[i + 1 : tree.rindex("}")]
                out, d, start = [], 0, 0
                for j, c in enumerate(inner):
                    if c == "{":
                        d += 1
                    elif c == "}":
                        d -= 1
                    elif c == "," and d == 0:
                        out.append(inner[start:j])
                        start = j + 1
                out.append(inner[start:])
                return [p for part in out if part.strip() for p in expand_use(prefix + part.strip())]
            depth += 1
    return [tree]


def references(path, mod):
    text = strip_comments(open(path).read())
    paths = []
    for m in re.finditer(r"\buse\s+([^;]+);", text):
        paths += expand_use(m.group(1))
    paths += re.findall(r"(?<![\w:])((?:crate|super)(?:::\w+)+)", text)
    out = []
    for p in paths:
        p = re.sub(r"\s+as\s+\w+$", "", p.strip())
        segs = p.split("::")
        if segs[0] == "crate":
            segs = segs[1:]
        elif segs[0] == "super":
            base = list(mod)
            # a mod.rs's `super` is its folder's parent; a file's is its folder
            is_dir = path.endswith("mod.rs")
            base = base[:-1] if not is_dir else base[:-1]
            while segs and segs[0] == "super":
                segs = segs[1:]
                if segs and segs[0] == "super":
                    base = base[:-1]
            segs = base + segs
        else:
            continue
        out.append(segs)
    return out


def resolve(segs, files):
    for n in range(len(segs), 0, -1):
        if tuple(segs[:n]) in files:
            return tuple(segs[:n])
    return None


def sccs(graph):
    index, low, stack, on, out, i = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = i[0]
        i[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                visit(w)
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
                out.append(sorted(comp))

    sys.setrecursionlimit(10000)
    for v in list(graph):
        if v not in index:
            visit(v)
    return out


def main():
    files = module_files()
    folder_graph = defaultdict(set)
    sibling_graph = defaultdict(set)
    upward = []
    for mod, path in sorted(files.items()):
        if not mod:
            continue
        for segs in references(path, list(mod)):
            target = resolve(segs, files)
            if not target or target == mod:
                continue
            if target[0] == "cli" and mod[0] != "cli":
                upward.append(f"{path} -> crate::{'::'.join(target)}")
            if target[0] != mod[0]:
                folder_graph[mod[0]].add(target[0])
            elif len(mod) >= 2 and len(target) >= 2 and mod[:-1] == target[:-1]:
                sibling_graph[mod].add(target)
    print("## Import loops between folders")
    loops = sccs(folder_graph)
    print("\n".join("- " + " <-> ".join(c) for c in loops) or "none")
    print("\n## Import loops between sibling files")
    loops = sccs(sibling_graph)
    print("\n".join("- " + " <-> ".join("/".join(m) for m in c) for c in loops) or "none")
    print("\n## Upward imports (library -> cli)")
    print("\n".join("- " + u for u in sorted(set(upward))) or "none")
    print("\n## Files over 600 lines of code")
    big = []
    for mod, path in files.items():
        code = [l for l in strip_comments(open(path).read()).splitlines() if l.strip()]
        if len(code) > 600:
            big.append((len(code), path))
    print("\n".join(f"- {p}: {n}" for n, p in sorted(big, reverse=True)) or "none")
    print("\n## Functions over 150 lines")
    long = []
    fn_re = re.compile(r"^\s*(pub(\([\w:]+\))?\s+)?(const\s+)?(unsafe\s+)?fn\s+(\w+)")
    for mod, path in files.items():
        lines = strip_comments(open(path).read()).splitlines()
        k = 0
        while k < len(lines):
            m = fn_re.match(lines[k])
            if not m:
                k += 1
                continue
            depth, started, j = 0, False, k
            while j < len(lines):
                s = re.sub(r"'(\\.|[^'\\])'", "", re.sub(r'"(\\.|[^"\\])*"', '""', lines[j]))
                if not started and ";" in s and "{" not in s:
                    break
                depth += s.count("{") - s.count("}")
                started = started or "{" in s
                if started and depth <= 0:
                    break
                j += 1
            if started and j - k + 1 > 150:
                long.append((j - k + 1, f"{path}: {m.group(5)}"))
            k += 1
    print("\n".join(f"- {p}: {n}" for n, p in sorted(long, reverse=True)) or "none")


main()
