#!/usr/bin/python3
"""Every command block of README.md and docs/TUTORIAL.md runs and succeeds (CTest "readme_commands").

    /usr/bin/python3 tests/readme/test_readme_commands.py BUILD_DIR [--skip-python]

A command block is a fenced block marked ```sh; each of its lines (a trailing comment dropped,
a line ending in a backslash joined with the next) runs with bash from the repository's root.
`build/` in a command is BUILD_DIR and `/tmp/cdpr-tour` is a fresh temporary folder, so the
commands write nowhere else. Blocks without the `sh` mark (the quick start's two whole jobs,
code in other languages) are not run. Exits non-zero naming the file, line, command and its
output when a command fails. --skip-python skips the blocks that import the Python module (a
build without it, such as the sanitizer build).
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DOCS = ["README.md", "docs/TUTORIAL.md"]


def commands(path):
    """(line number, command) of every ```sh block of the file."""
    out, inside, pending, start = [], False, "", 0
    with open(os.path.join(REPO, path), encoding="utf-8") as f:
        for n, line in enumerate(f, 1):
            s = line.rstrip("\n")
            if s.startswith("```"):
                inside = s.strip() == "```sh" if not inside else False
                continue
            if not inside:
                continue
            if not pending:
                start = n
            if s.endswith("\\"):
                pending += s[:-1] + " "
                continue
            cmd = re.sub(r"\s+#\s.*$", "", pending + s).strip()
            pending = ""
            if cmd and not cmd.startswith("#"):
                out.append((start, cmd))
    return out


def main():
    args = sys.argv[1:]
    skip_python = "--skip-python" in args
    args = [a for a in args if a != "--skip-python"]
    if len(args) != 1:
        raise SystemExit(__doc__)
    build = os.path.abspath(args[0])
    tmp = tempfile.mkdtemp(prefix="cdpr-tour-")
    failures, ran = [], 0
    try:
        for doc in DOCS:
            if not os.path.exists(os.path.join(REPO, doc)):
                continue
            for n, cmd in commands(doc):
                # A build without the Python module (CDPR_PYTHON off, the sanitizer build).
                if skip_python and ("import cdpr" in cmd or "examples/python/" in cmd):
                    print(f"skip {doc}:{n}: {cmd} (no Python module in this build)")
                    continue
                run = re.sub(r"(?<![\w/.-])build/", build + "/", cmd).replace("/tmp/cdpr-tour", tmp)
                env = dict(os.environ, PYTHONPATH=os.path.join(build, "python"))
                r = subprocess.run(["bash", "-c", "set -o pipefail; " + run], cwd=REPO, env=env,
                                   capture_output=True, text=True, timeout=600)
                ran += 1
                status = "ok  " if r.returncode == 0 else "FAIL"
                print(f"{status} {doc}:{n}: {cmd}")
                if r.returncode != 0:
                    failures.append(f"{doc}:{n}: `{cmd}` exited {r.returncode}\n"
                                    f"{r.stdout[-2000:]}{r.stderr[-2000:]}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    if ran == 0:
        failures.append("no ```sh command block found in " + ", ".join(DOCS))
    if failures:
        print(f"\n{len(failures)} failure(s):", file=sys.stderr)
        for f in failures:
            print("FAIL " + f, file=sys.stderr)
        sys.exit(1)
    print(f"\nOK: {ran} documented commands ran")


if __name__ == "__main__":
    main()
