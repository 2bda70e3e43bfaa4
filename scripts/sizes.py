#!/usr/bin/env python3
"""Reports the C++ functions over 80 lines and the files over 600 lines outside tests/ (issue #35's
sizes a reader can hold). A report, not a gate: it prints and exits 0. With --max-function and
--max-file other bounds; with --all every function's length, longest first.

A function is a brace block opened, outside any other function body, after a header that ends
in `)` (optionally followed by qualifiers, an initializer list or a trailing return type) and is
not a control statement, a class, a namespace or an initializer. Its length counts the lines from
the header's first line to the closing brace. Comments and string literals are blanked first, so
their braces do not count.
"""
import argparse
import os
import re
import subprocess
import sys

CONTROL = re.compile(r"^\s*(if|for|while|switch|catch|do|else|try)\b")
NOT_A_FUNCTION = re.compile(r"\b(namespace|class|struct|enum|union)\b|=\s*$|^\s*(extern\s+\"C\")")


def blank(text):
    """Comments, string and character literals replaced by spaces; newlines kept."""
    out, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
            out.append(" " * (j - i))
            i = j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c == 'R' and text.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', text[i:])
            if not m:
                out.append(c)
                i += 1
                continue
            end = text.find(")" + m.group(1) + '"', i)
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            j = min(j + 1, n)
            out.append(c + " " * (j - i - 2) + c if j - i >= 2 else c)
            i = j
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    text = blank(open(path, encoding="utf-8", errors="replace").read())
    found = []
    depth = 0           # brace depth
    body_depth = None   # the depth a function body opened at, while inside one
    header_start = 0    # offset where the current statement header began
    start_line = None
    for i, c in enumerate(text):
        if c in ";}{" and body_depth is None and c != "{":
            header_start = i + 1
        if c == "{":
            if body_depth is None:
                header = text[header_start:i]
                h = " ".join(header.split())
                is_function = (
                    re.search(r"\)\s*(const|noexcept|override|final|mutable|->[^{]*|:[^{]*|\s)*$", h)
                    and not CONTROL.search(h)
                    and not NOT_A_FUNCTION.search(h)
                    and not h.startswith("#")
                )
                if is_function:
                    body_depth = depth
                    stripped = len(header) - len(header.lstrip())
                    start_line = text.count("\n", 0, header_start + stripped) + 1
                    name = re.search(r"([~\w:<>]+)\s*\([^()]*(\([^()]*\)[^()]*)*\)[^)]*$", h)
                    fname = name.group(1) if name else h[:60]
                else:
                    header_start = i + 1
            depth += 1
        elif c == "}":
            depth -= 1
            if body_depth is not None and depth == body_depth:
                end_line = text.count("\n", 0, i) + 1
                found.append((end_line - start_line + 1, fname, start_line))
                body_depth = None
            if body_depth is None:
                header_start = i + 1
    return found


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-function", type=int, default=80)
    ap.add_argument("--max-file", type=int, default=600)
    ap.add_argument("--all", action="store_true")
    a = ap.parse_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    files = subprocess.run(["git", "-C", root, "ls-files", "*.cpp", "*.hpp", "*.h"],
                           capture_output=True, text=True, check=True).stdout.split()
    files = [f for f in files if not f.startswith("tests/")]
    long_files, long_functions, count = [], [], 0
    for f in files:
        p = os.path.join(root, f)
        lines = sum(1 for _ in open(p, encoding="utf-8", errors="replace"))
        if lines > a.max_file:
            long_files.append((lines, f))
        for length, name, line in functions(p):
            count += 1
            if a.all or length > a.max_function:
                long_functions.append((length, f"{f}:{line}", name))
    print(f"sizes: {len(files)} files outside tests/, {count} functions")
    print(f"sizes: {len(long_files)} files over {a.max_file} lines")
    for lines, f in sorted(long_files, reverse=True):
        print(f"  {lines:5d}  {f}")
    print(f"sizes: {len(long_functions)} functions over {a.max_function} lines"
          if not a.all else "sizes: every function")
    for length, where, name in sorted(long_functions, reverse=True):
        print(f"  {length:5d}  {where}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
