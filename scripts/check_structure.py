#!/usr/bin/python3
"""Structure checks on the source tree (Python standard library only).

(a) Layers: core (pure) <- sim, io <- app <- apps. Checked on #include lines:
    - core-layer files (include/memsnav/{core,allan,calib,legacy,run,sensor,speccheck,spectral,theory,nav}/
      and src/core/) include no memsnav/io, memsnav/sim or memsnav/app header;
    - sim (include/memsnav/{sim,experiment}/, src/sim/) includes no io or app header;
    - io (include/memsnav/io/, src/io/) includes no app header;
    - nothing in include/ or src/ includes a file from apps/.
(b) No file in src/, include/ or apps/ over 600 lines unless one of its first 15 lines starts with
    "// Why this file is long:".
(c) No function body over 150 lines (brace matching on the source with comments, strings and
    preprocessor lines removed; lambdas at namespace scope count as functions).

Exit status: 1 when (a) fails; (b) and (c) are warnings unless --strict (or MEMSNAV_STRUCTURE_STRICT=1
in the environment), which makes them fatal too. Usage: check_structure.py [--root DIR] [--strict]
"""

import argparse
import os
import re
import sys
from pathlib import Path

MAX_FILE_LINES = 600
MAX_FUNCTION_LINES = 150
REASON = "// Why this file is long:"
SOURCE_SUFFIXES = {".cpp", ".hpp", ".h", ".cc", ".hh", ".ipp"}

CORE_FOLDERS = {"core", "allan", "calib", "legacy", "run", "sensor", "speccheck", "spectral", "theory", "nav"}
SIM_FOLDERS = {"sim", "experiment"}
# What each layer may not include (by layer name of the included header).
FORBIDDEN = {
    "core": {"io", "sim", "app"},
    "sim": {"io", "app"},
    "io": {"app"},
    "app": set(),
}

INCLUDE_RE = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]')


def layer_of_header(path_in_include: str):
    """Layer of a header named as memsnav/<folder>/..., or None for non-memsnav headers."""
    parts = path_in_include.split("/")
    if len(parts) < 3 or parts[0] != "memsnav":
        return None
    folder = parts[1]
    if folder in CORE_FOLDERS:
        return "core"
    if folder in SIM_FOLDERS:
        return "sim"
    if folder in ("io", "app"):
        return folder
    return "unknown:" + folder


def layer_of_file(rel: Path):
    """Layer of a project file (relative to the root), 'apps' for the CLI, None when not layered."""
    parts = rel.parts
    if parts[0] == "include" and len(parts) >= 3 and parts[1] == "memsnav":
        return layer_of_header("/".join(parts[1:]))
    if parts[0] == "src" and len(parts) >= 3:
        folder = parts[1]
        if folder == "core":
            return "core"
        if folder in ("sim", "io", "app"):
            return folder
        return "unknown:" + folder
    if parts[0] == "apps":
        return "apps"
    return None


def source_files(root: Path):
    for top in ("src", "include", "apps"):
        base = root / top
        if not base.is_dir():
            continue
        for p in sorted(base.rglob("*")):
            if p.is_file() and p.suffix in SOURCE_SUFFIXES:
                yield p


def check_includes(root: Path, path: Path, text: str, errors: list, warnings: list):
    rel = path.relative_to(root)
    layer = layer_of_file(rel)
    if layer is None or layer == "apps":
        return
    if layer.startswith("unknown:"):
        warnings.append(f"{rel}: folder '{layer[8:]}' has no layer in scripts/check_structure.py; add it")
        return
    for lineno, line in enumerate(text.splitlines(), 1):
        m = INCLUDE_RE.match(line)
        if not m:
            continue
        name = m.group(2)
        # Resolve quoted relative includes: a file next to this one, or a path that climbs out of it.
        target_layer = layer_of_header(name)
        if m.group(1) == '"' and target_layer is None:
            resolved = (path.parent / name).resolve()
            try:
                target_rel = resolved.relative_to(root.resolve())
            except ValueError:
                target_rel = None
            if target_rel is not None and resolved.exists():
                if target_rel.parts[0] == "apps":
                    errors.append(f"{rel}:{lineno}: includes {name} from apps/ (the CLI); nothing below it may")
                    continue
                target_layer = layer_of_file(target_rel)
        if "apps/" in name:
            errors.append(f"{rel}:{lineno}: includes {name} from apps/ (the CLI); nothing below it may")
            continue
        if target_layer is None or target_layer.startswith("unknown:"):
            continue
        if target_layer in FORBIDDEN[layer]:
            errors.append(f"{rel}:{lineno}: {layer} file includes {name} ({target_layer} layer): "
                          f"core <- sim, io <- app <- apps, nothing points back up")


def strip_code(text: str) -> str:
    """Blank out comments, string/char literals and preprocessor lines, keeping newlines (line numbers)."""
    out = []
    i, n = 0, len(text)
    at_line_start = True
    while i < n:
        c = text[i]
        if at_line_start:
            j = i
            while j < n and text[j] in " \t":
                j += 1
            if j < n and text[j] == "#":  # preprocessor line, with continuations
                while j < n:
                    if text[j] == "\n" and text[j - 1] != "\\":
                        break
                    if text[j] == "\n":
                        out.append("\n")
                    j += 1
                i = j
                continue
        at_line_start = False
        if c == "\n":
            out.append(c)
            at_line_start = True
            i += 1
        elif text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
        elif c == '"':
            # Raw string R"delim( ... )delim" (prefix letters already copied).
            if i > 0 and text[i - 1] == "R":
                open_paren = text.find("(", i)
                delim = text[i + 1:open_paren]
                end = text.find(")" + delim + '"', open_paren)
                end = n if end < 0 else end + len(delim) + 2
            else:
                end = i + 1
                while end < n and text[end] != '"' and text[end] != "\n":
                    end += 2 if text[end] == "\\" else 1
                end += 1
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
        elif c == "'":
            # Digit separator (1'000'000) when inside a number token, else a character literal.
            k = i - 1
            while k >= 0 and (text[k].isalnum() or text[k] in "._"):
                k -= 1
            if i > 0 and text[i - 1].isalnum() and k + 1 < i and text[k + 1].isdigit():
                i += 1
                continue
            end = i + 1
            while end < n and text[end] != "'" and text[end] != "\n":
                end += 2 if text[end] == "\\" else 1
            out.append("' '")
            i = end + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


CONTROL = {"if", "for", "while", "switch", "catch", "do", "else", "try"}
QUALIFIERS = r"(?:\s*(?:const|noexcept(?:\([^()]*\))?|override|final|mutable|volatile|&&|&|->[^{;]*|"\
             r"requires[^{;]*|try))*\s*$"
FUNC_HEAD_RE = re.compile(r"\)" + QUALIFIERS)
INIT_LIST_RE = re.compile(r"\)\s*(?:noexcept)?\s*:(?!:)")


def function_name(head: str) -> str:
    """Name before the parameter list: the identifier before the last top-level '(...)' of the head."""
    h = head.rstrip()
    m = INIT_LIST_RE.search(h)
    if m:
        h = h[:m.start() + 1]
    # Drop trailing qualifiers back to the closing parenthesis.
    close = h.rfind(")")
    if close < 0:
        return "?"
    depth = 0
    for k in range(close, -1, -1):
        if h[k] == ")":
            depth += 1
        elif h[k] == "(":
            depth -= 1
            if depth == 0:
                before = h[:k].rstrip()
                if before.endswith("]"):
                    return "lambda"
                m = re.search(r"([A-Za-z_~][\w:~<>]*|operator\s*\S+)\s*$", before)
                return m.group(1) if m else "?"
    return "?"


def long_functions(code: str):
    """(name, first line, last line) of every function body, by brace matching on stripped code."""
    found = []
    # Stack entries: ("scope" | "init" | "func", start line, name)
    stack = []
    head_start = 0
    line = 1
    for i, c in enumerate(code):
        if c == "\n":
            line += 1
        elif c == ";":
            if not stack or stack[-1][0] == "scope":
                head_start = i + 1
        elif c == "{":
            if stack and stack[-1][0] in ("func", "block"):  # a block inside a function body
                stack.append(("block", line, ""))
                continue
            head = code[head_start:i]
            words = re.findall(r"[A-Za-z_]\w*", head)
            first = words[0] if words else ""
            if INIT_LIST_RE.search(head) and not FUNC_HEAD_RE.search(head) and not head.rstrip().endswith("}"):
                stack.append(("init", line, ""))  # member brace-init in a constructor's initializer list
            elif (FUNC_HEAD_RE.search(head) or (INIT_LIST_RE.search(head) and head.rstrip().endswith("}"))) \
                    and first not in CONTROL:
                stack.append(("func", line, function_name(head)))
            else:
                stack.append(("scope", line, ""))
                head_start = i + 1
        elif c == "}":
            if not stack:
                continue
            kind, start, name = stack.pop()
            if kind == "func":
                found.append((name, start, line))
                head_start = i + 1
            elif kind == "scope":
                head_start = i + 1
            # "init" keeps the head going: the constructor body follows.
    return found


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--root", default=str(Path(__file__).resolve().parent.parent))
    ap.add_argument("--strict", action="store_true", help="file and function lengths fail the check too")
    args = ap.parse_args()
    strict = args.strict or os.environ.get("MEMSNAV_STRUCTURE_STRICT", "") not in ("", "0")
    root = Path(args.root).resolve()

    layer_errors, layer_warnings, long_files, long_funcs = [], [], [], []
    files = list(source_files(root))
    for path in files:
        text = path.read_text(encoding="utf-8", errors="replace")
        rel = path.relative_to(root)
        check_includes(root, path, text, layer_errors, layer_warnings)
        lines = text.splitlines()
        if len(lines) > MAX_FILE_LINES and not any(l.startswith(REASON) for l in lines[:15]):
            long_files.append(f"{rel}: {len(lines)} lines (> {MAX_FILE_LINES}) and no '{REASON}' line at the top")
        for name, first, last in long_functions(strip_code(text)):
            if last - first + 1 > MAX_FUNCTION_LINES:
                long_funcs.append(f"{rel}:{first}: function {name} is {last - first + 1} lines (> {MAX_FUNCTION_LINES})")

    print(f"check_structure: {len(files)} files under src/ include/ apps/ ({'strict' if strict else 'lenient'})")
    for w in layer_warnings:
        print("warning: " + w)
    for title, items in (("(a) include graph", layer_errors), ("(b) long files", long_files),
                         ("(c) long functions", long_funcs)):
        fatal = title.startswith("(a)") or strict
        print(f"{title}: {len(items)} offender(s){'' if fatal or not items else ' [warning only; --strict or MEMSNAV_STRUCTURE_STRICT=1 makes it fatal]'}")
        for item in items:
            print(("  error: " if fatal else "  warning: ") + item)
    failed = bool(layer_errors) or (strict and (long_files or long_funcs))
    print("check_structure: " + ("FAILED" if failed else "OK"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
