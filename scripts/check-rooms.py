#!/usr/bin/env python3
"""The include graph of the library's rooms (folders of include/pcl_pwclo and src), derived from
the #include lines of the tracked sources; fails when a room includes a room that includes it back
(docs/where-things-are.md, "The rooms"). Usage: scripts/check-rooms.py [--print]"""
import collections
import os
import re
import subprocess
import sys


def room(path):
    """The room of a repository path: its first folder under include/pcl_pwclo/ or src/, "top"
    for the files directly there (and impl/, the top's template bodies), tools/X for a tool."""
    for root in ("include/pcl_pwclo/", "src/"):
        if path.startswith(root):
            parts = path[len(root):].split("/")
            break
    else:
        return None
    if len(parts) == 1 or parts[0] == "impl":
        return "top"
    if parts[0] == "tools":
        return "tools/" + parts[1] if len(parts) > 2 else "tools"
    return parts[0]


def include_graph(files):
    edges = collections.defaultdict(set)
    for f in files:
        here = room(f)
        if here is None or not f.endswith((".h", ".hpp", ".cpp")):
            continue
        with open(f, encoding="utf-8") as text:
            for inc in re.findall(r'^#include "([^"]+)"', text.read(), re.M):
                if inc.startswith("pcl_pwclo/"):
                    there = room("include/" + inc)
                elif "/" in inc:
                    there = room("src/" + inc)
                else:
                    continue  # a file beside this one: the same room
                if there and there != here:
                    edges[here].add(there)
    return edges


def loops(edges):
    """Every edge a -> b where b reaches a back."""
    def reach(start):
        seen, stack = set(), [start]
        while stack:
            for nxt in edges.get(stack.pop(), ()):
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        return seen
    return sorted((a, b) for a in edges for b in edges[a] if a in reach(b))


def main():
    os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    files = subprocess.run(["git", "ls-files", "include", "src"], capture_output=True, text=True,
                           check=True).stdout.split()
    edges = include_graph(files)
    if "--print" in sys.argv[1:]:
        for r in sorted(edges):
            print(r, "->", " ".join(sorted(edges[r])))
    bad = loops(edges)
    for a, b in bad:
        print(f"check-rooms: {a}/ includes {b}/, which includes {a}/ back (directly or through others): "
              "move the shared part into a room below both (docs/where-things-are.md)", file=sys.stderr)
    if bad:
        return 1
    print(f"check-rooms: {len(edges)} rooms, no include loop")
    return 0


if __name__ == "__main__":
    sys.exit(main())
