#!/usr/bin/env python3
"""Checks that the docs and the code name the same commands, options and scene keys.

The code is the one source: each command's options and their descriptions
(`penrelief COMMAND --help`, app/*_cmd.cc) and the scene keys
(`penrelief scene --keys`, render/scene/scene_keys.cc). The docs carry
generated blocks between `<!-- generated: NAME -->` and `<!-- end generated -->`:
the README's command table, one option table per command in docs/commands.md,
and the scene-key table in docs/scene.md. A check fails when
  - a block differs from what the code generates (an option, command or key
    added, changed or removed in the code and not in the docs, or edited in
    the docs alone), or a command has no option table;
  - a command line in the docs (`penrelief CMD ... --opt`, in code blocks or
    inline code) names a command or an option that does not exist;
  - a scene key in the docs (inline `section.key`, or a key in a TOML block's
    scene section) is not in the registry;
  - a relative link or image leads to no file.
Adding an option or a key is one change in the code (its `Describe` line or
its registry entry); `--write` then regenerates the blocks.
  tools/check_docs.py BINARY [ROOT]            exit 1 naming each mismatch
  tools/check_docs.py BINARY [ROOT] --write    rewrite the generated blocks
  tools/check_docs.py BINARY [ROOT] --self-test  plant each kind of mismatch in a copy
"""
import pathlib
import re
import shutil
import subprocess
import sys
import tempfile

BEGIN = re.compile(r"<!-- generated: ([a-z-]+(?: [a-z]+)?)[^>]*-->\n")
END = "<!-- end generated -->"
SHELL_BREAK = re.compile(r"\s(?:\||;|&&|\|\||>|>>|2>|#)\s?")


class Code:
    """What the binary says: commands with briefs and options, and scene keys."""

    def __init__(self, binary):
        top = self.run(binary, "--help")
        block = top.split("\ncommands:\n", 1)[1].split("\n\n", 1)[0]
        self.briefs = dict(re.findall(r"^  ([a-z]+)  +(.+)$", block, re.M))
        self.options = {}  # command -> [(names, value, text, default)]
        for c in self.briefs:
            rows = []
            text = self.run(binary, c, "--help").split("\noptions:\n", 1)[1]
            for line in text.splitlines():
                left, _, right = line.strip().partition("  ")
                default = ""
                m = re.search(r" \[default: (.*)\]$", right.strip())
                if m:
                    default, right = m.group(1), right.strip()[: m.start()]
                # "-o, --output OUT.svg": the names, then what the value is.
                tokens = left.split()
                names = [t.rstrip(",") for t in tokens if t.startswith("-")]
                value = " ".join(t for t in tokens if not t.startswith("-"))
                rows.append((names, value, right.strip(), default))
            self.options[c] = rows
        self.keys_markdown = self.run(binary, "scene", "--keys")
        self.keys = set(re.findall(r"^\| `([a-z_]+\.[a-z_0-9]+)` \|", self.keys_markdown, re.M))

    @staticmethod
    def run(binary, *args):
        return subprocess.run([binary, *args], check=True, capture_output=True, text=True).stdout

    def option_names(self, command):
        return {n for names, *_ in self.options.get(command, []) for n in names}

    def sections(self):
        return {k.split(".")[0] for k in self.keys}


def cell(text):
    return text.replace("|", "\\|")


def generated(code, name):
    """The text of the block NAME, or None when NAME is not a block the code makes."""
    if name == "commands":
        rows = ["| command | what it does |", "| --- | --- |"]
        rows += [f"| [`{c}`](docs/commands.md#{c}) | {cell(b)} |" for c, b in code.briefs.items()]
        return "\n".join(rows) + "\n"
    if name == "scene-keys":
        return code.keys_markdown
    m = re.fullmatch(r"options ([a-z]+)", name)
    if m and m.group(1) in code.options:
        rows = ["| option | what it does | default |", "| --- | --- | --- |"]
        for names, value, text, default in code.options[m.group(1)]:
            shown = ", ".join(f"`{n}`" for n in names) + (f" `{value}`" if value else "")
            rows.append(f"| {cell(shown)} | {cell(text)} | {cell(default)} |")
        return "\n".join(rows) + "\n"
    return None


def blocks(text):
    """[(name, start of body, end of body)] for each generated block."""
    out = []
    for m in BEGIN.finditer(text):
        end = text.find(END, m.end())
        out.append((m.group(1), m.end(), end))
    return out


def doc_files(root):
    files = [root / "README.md"] + sorted((root / "docs").rglob("*.md"))
    return [f for f in files if f.exists() and "bench" not in f.relative_to(root).parts[:-1]]


def check_blocks(code, root, failures, write=False):
    seen = set()
    for f in doc_files(root):
        text = f.read_text()
        new, pos = "", 0
        for name, start, end in blocks(text):
            rel = f.relative_to(root)
            if end < 0:
                failures.append(f"{rel}: block '{name}' has no '{END}'")
                continue
            want = generated(code, name)
            seen.add(name)
            if want is None:
                failures.append(f"{rel}: block '{name}' names nothing the code has")
                continue
            if text[start:end] != want and not write:
                failures.append(f"{rel}: block '{name}' is not what the code says "
                                f"({diff_summary(text[start:end], want)}); "
                                f"run tools/check_docs.py BINARY --write")
            new += text[pos:start] + want
            pos = end
        if write and pos:
            f.write_text(new + text[pos:])
    wanted = {"commands", "scene-keys"} | {f"options {c}" for c in code.options}
    for name in sorted(wanted - seen):
        failures.append(f"the docs have no generated block '{name}' "
                        f"(README.md for commands, docs/commands.md for options, "
                        f"docs/scene.md for scene-keys)")


def diff_summary(have, want):
    h, w = set(have.splitlines()), set(want.splitlines())
    gone = [line for line in want.splitlines() if line not in h]
    extra = [line for line in have.splitlines() if line not in w]
    parts = []
    if gone:
        parts.append("the code has, the docs lack: " + "; ".join(s[:70] for s in gone[:3]))
    if extra:
        parts.append("the docs have, the code lacks: " + "; ".join(s[:70] for s in extra[:3]))
    return ", ".join(parts) or "order or spacing"


def code_texts(text):
    """Command-like texts: each fenced code line (continuations joined) and inline span."""
    out = []
    fence = None
    pending = ""
    for line in text.splitlines():
        if line.startswith("```"):
            fence = None if fence is not None else line[3:].strip()
            continue
        if fence is not None:
            pending += line.rstrip("\\") + " "
            if not line.endswith("\\"):
                out.append(("block", fence, pending))
                pending = ""
        else:
            out += [("span", "", s) for s in re.findall(r"`([^`\n]+)`", line)]
    return out


def check_command_lines(code, text, rel, failures):
    commands = set(code.briefs)
    for kind, fence, snippet in code_texts(text):
        if kind == "block" and fence in ("gcode", "toml", "json"):
            continue  # not a shell: "; penrelief pen 2/3" is a G-code comment
        for m in re.finditer(r"(?:^|[\s/(])penrelief(?:\s+([A-Za-z-][\w-]*))?", snippet):
            word = m.group(1) or ""
            rest = SHELL_BREAK.split(snippet[m.end():])[0]
            if word.startswith("-"):
                if word not in ("--help", "-h", "--version", "-V"):
                    failures.append(f"{rel}: `penrelief {word}`: no such option")
                continue
            if not word or word[0].isupper() or word in ("is", "and", "or"):
                continue
            if word not in commands:
                if kind == "block":
                    failures.append(f"{rel}: `penrelief {word}`: no such command")
                continue
            check_options(code, word, rest, rel, failures)
        if kind == "span":
            m = re.match(r"^([a-z]+) (-.*)$", snippet)
            if m and m.group(1) in commands:
                check_options(code, m.group(1), m.group(2), rel, failures)


def check_options(code, command, rest, rel, failures):
    known = code.option_names(command) | {"-h", "--help"}
    for token in rest.split():
        if re.fullmatch(r"--?[a-zA-Z][\w-]*(=.*)?", token):
            name = token.split("=")[0]
            if name not in known:
                failures.append(f"{rel}: `penrelief {command} {name}`: {command} has no {name}")


def check_scene_keys(code, text, rel, failures):
    sections = code.sections()
    key = re.compile(r"^(%s)\.([a-z_][a-z_0-9]*)(?:\s*=.*)?$" % "|".join(sorted(sections)))
    for kind, lang, snippet in code_texts(text):
        if kind == "span":
            m = key.match(snippet.strip())
            if m and f"{m.group(1)}.{m.group(2)}" not in code.keys:
                failures.append(f"{rel}: `{m.group(1)}.{m.group(2)}` is not a scene key")
    section = None
    fence = None
    for line in text.splitlines():
        if line.startswith("```"):
            fence = None if fence is not None else line[3:].strip()
            section = None
            continue
        if fence != "toml":
            continue
        m = re.match(r"^\s*\[([a-z_]+)\]", line)
        if m:
            section = m.group(1)
            continue
        m = re.match(r"^\s*([a-z_][a-z_0-9]*)\s*=", line)
        if m and section in sections and f"{section}.{m.group(1)}" not in code.keys:
            failures.append(f"{rel}: `{section}.{m.group(1)}` (a TOML block) is not a scene key")


def check_links(f, text, rel, root, source, failures):
    """Relative links and images lead to files that exist (anchors are not checked);
    outside README.md and docs/ they are looked for in `source`."""
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if re.match(r"^[a-z]+:|^#", target):
            continue
        path = (f.parent / target.split("#")[0]).resolve()
        inside = path.relative_to(root.resolve()) if path.is_relative_to(root.resolve()) else None
        if not path.exists() and not (inside is not None and (source / inside).exists()):
            failures.append(f"{rel}: the link {target} leads nowhere")


def check(code, root, write=False, source=None):
    failures = []
    check_blocks(code, root, failures, write)
    for f in doc_files(root):
        text = f.read_text()
        rel = f.relative_to(root)
        check_command_lines(code, text, rel, failures)
        check_scene_keys(code, text, rel, failures)
        check_links(f, text, rel, root, source or root, failures)
    return failures


def self_test(code, root):
    """Each planted mismatch must fail; the untouched copy must pass."""
    problems = []

    def attempt(label, plant=None, mutate=None, expect=""):
        with tempfile.TemporaryDirectory() as d:
            copy = pathlib.Path(d)
            shutil.copy(root / "README.md", copy / "README.md")
            shutil.copytree(root / "docs", copy / "docs")
            if plant:
                plant(copy)
            c = code
            if mutate:
                import copy as cp
                c = cp.deepcopy(code)
                mutate(c)
            failures = check(c, copy, source=root)
        if plant is None and mutate is None:
            if failures:
                problems.append(f"the untouched docs fail: {failures}")
        elif not any(expect in f for f in failures):
            problems.append(f"planted {label}: not caught ({failures})")

    def append(path, text):
        def plant(copy):
            with open(copy / path, "a") as f:
                f.write(text)
        return plant

    def edit(path, old, new):
        def plant(copy):
            p = copy / path
            text = p.read_text()
            if old not in text:
                raise SystemExit(f"self-test: {path} lacks {old!r}")
            p.write_text(text.replace(old, new, 1))
        return plant

    def add_option(c):
        c.options["render"].append((["--planted"], "", "an option the docs lack", ""))

    def add_key(c):
        c.keys.add("style.planted_key")
        c.keys_markdown += "| `style.planted_key` | 1 | number | planted |\n"

    def add_command(c):
        c.briefs["planted"] = "a command the docs lack"
        c.options["planted"] = [(["-h", "--help"], "", "print this help and exit", "")]

    attempt("nothing")
    attempt("an option in the code only", mutate=add_option, expect="--planted")
    attempt("a scene key in the code only", mutate=add_key, expect="style.planted_key")
    attempt("a command in the code only", mutate=add_command, expect="planted")
    attempt("an option in the docs only", expect="--planted",
            plant=append("README.md", "\n```sh\npenrelief render a.toml --planted -o a.svg\n```\n"))
    attempt("an option in the docs' prose only", expect="--planted",
            plant=append("docs/commands.md", "\nThen `plot --sim --planted`.\n"))
    attempt("an option row in the docs only", expect="options render",
            plant=edit("docs/commands.md", "| `--png` `OUT.png` |",
                       "| `--planted` | planted | |\n| `--png` `OUT.png` |"))
    attempt("a scene key in the docs only", expect="style.planted_key",
            plant=edit("docs/scene.md", "\n## ", "\nSee `style.planted_key`.\n\n## "))
    attempt("a scene key in a TOML block only", expect="view.planted",
            plant=edit("docs/scene.md", "\n## ", "\n```toml\n[view]\nplanted = 1\n```\n\n## "))
    attempt("a command row removed", expect="'commands'",
            plant=edit("README.md", "| [`demo`](docs/commands.md#demo) |", "| demo gone |"))
    attempt("a link to nothing", expect="leads nowhere",
            plant=append("docs/commands.md", "\nSee [the planted page](planted.md).\n"))
    attempt("an unknown command", expect="no such command",
            plant=append("README.md", "\n```sh\nbuild/app/penrelief frob x\n```\n"))
    for p in problems:
        print(p, file=sys.stderr)
    print(f"check_docs self-test: {len(problems)} problems")
    return 1 if problems else 0


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if not args:
        sys.exit(__doc__)
    binary = args[0]
    root = pathlib.Path(args[1] if len(args) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    code = Code(binary)
    if "--self-test" in sys.argv:
        return self_test(code, root)
    write = "--write" in sys.argv
    failures = check(code, root, write)
    for f in failures:
        print(f, file=sys.stderr)
    print(f"check_docs: {len(code.briefs)} commands, "
          f"{sum(len(o) for o in code.options.values())} options, {len(code.keys)} scene keys; "
          f"{len(failures)} mismatches" + (" (blocks rewritten)" if write else ""))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
