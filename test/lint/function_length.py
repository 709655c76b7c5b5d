#!/usr/bin/env python3
"""Lists the C++ functions in src/ and include/ longer than a limit (default 120 lines), from the
line of the function's name to its closing brace, as lizard's `-L` counts them.

Uses lizard (PyPI) when it can be imported or is given as --lizard PATH; otherwise a brace counter
of its own (standard library only), which gives lizard's lengths on this code base (the test runs
both where lizard is present and they must agree). Exit 1 when a function is too long.
"""
import argparse
import os
import re
import subprocess
import sys

SIGNATURE_END = re.compile(
    r"\)\s*(?:const|override|final|noexcept|mutable|volatile|&|&&|\s)*(?:->\s*[\w:<>,\s*&]+)?\s*$", re.S)
INITIALIZER_LIST = re.compile(r"\)\s*(?:noexcept\s*)?:\s*[\w:<>]+\s*[({].*$", re.S)
NOT_A_FUNCTION = re.compile(r"^\s*(?:if|for|while|switch|catch|do|else|try|return)\b")


def strip_code(text):
    """Comments, string and character literals blanked out (newlines kept)."""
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
        elif c == '"' and text[max(0, i - 1)] == "R" and text.startswith('"(', i):
            j = text.find(')"', i)
            j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", text[i:j]))
            i = j
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(" " * (min(j + 1, n) - i))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


def functions(path):
    """(name line, end line, header) of every function body not inside another function."""
    text = strip_code(open(path, encoding="utf-8", errors="replace").read())
    found, stack, header_start = [], [], 0
    line = 1
    line_at = []  # line number of each offset, built lazily
    for i, c in enumerate(text):
        line_at.append(line)
        if c == "\n":
            line += 1
        if c in ";}":
            if c == "}" and stack:
                kind, start = stack.pop()
                if kind == "function":
                    found.append((start, line_at[i], path))
            header_start = i + 1
        elif c == "{":
            header = text[header_start:i]
            in_function = any(k == "function" for k, _ in stack)
            is_function = (not in_function and "(" in header and not NOT_A_FUNCTION.match(header) and
                           (SIGNATURE_END.search(header) or INITIALIZER_LIST.search(header)) and
                           not header.strip().startswith(("namespace", "struct", "class", "enum", "union")))
            if is_function:
                first_paren = header_start + header.index("(")
                stack.append(("function", line_at[first_paren]))
            else:
                stack.append(("block", 0))
            header_start = i + 1
    return found


def own_counts(files):
    return {(path, start): end - start + 1 for f in files for start, end, path in functions(f)}


def lizard_counts(files, lizard):
    cmd = ([lizard] if lizard else [sys.executable, "-m", "lizard"]) + ["-L", "1", "-C", "100000", "-a", "100",
                                                                       "-T", "nloc=100000", "-w"] + files
    out = subprocess.run(cmd, capture_output=True, text=True).stdout
    counts = {}
    for row in out.splitlines():
        m = re.match(r"(.+?):(\d+): warning: .* (\d+) length", row)
        if m:
            counts[(m.group(1), int(m.group(2)))] = int(m.group(3))
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("root")
    ap.add_argument("--limit", type=int, default=120)
    ap.add_argument("--lizard", default="", help="path of the lizard command (default: the lizard module, if any)")
    args = ap.parse_args()
    files = sorted(os.path.join(d, f) for top in ("src", "include") for d, _, fs in os.walk(os.path.join(args.root, top))
                   for f in fs if f.endswith((".cpp", ".h", ".hpp")))
    own = own_counts(files)
    have_lizard = bool(args.lizard and os.access(args.lizard, os.X_OK))
    if not have_lizard:
        try:
            import lizard  # noqa: F401
            have_lizard = True
            args.lizard = ""
        except ImportError:
            pass
    status = 0
    counts = own
    if have_lizard:
        counts = lizard_counts(files, args.lizard)
        # The two counters must agree on every long function (so that the fallback can be trusted).
        for key, n in sorted(counts.items()):
            if n > args.limit // 2 and own.get(key) != n:
                print("function_length: the built-in counter gives %s for %s:%d, lizard %d" % (own.get(key), *key, n))
                status = 1
    long_ones = sorted((n, key) for key, n in counts.items() if n > args.limit)
    for n, (path, start) in long_ones:
        print("function_length: %s:%d: %d lines (limit %d)" % (os.path.relpath(path, args.root), start, n, args.limit))
        status = 1
    if status == 0:
        print("function_length: %d functions in %d files, none longer than %d lines (%s)" %
              (len(counts), len(files), args.limit, "lizard" if have_lizard else "built-in counter"))
    return status


if __name__ == "__main__":
    sys.exit(main())
