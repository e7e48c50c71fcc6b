#!/usr/bin/python3
"""Shared helpers for the plot scripts in plots/ (run with the system /usr/bin/python3).

- Reading: `read_csv(path, required)` returns {column: list of str} and checks the columns;
  `read_json(path)`; `floats(table, column, path)` converts a column to a numpy array.
  Problems raise `InputError` whose message names the file and the column, e.g.
  "results/paper/logs/run_3.csv: missing column 'ex_m'". `main_guard` turns it into one
  line on stderr and exit code 2.
- Saving: `Outputs` collects rendered figures as bytes (PNG and SVG) and writes them only
  once every figure of the script has rendered, each through a temporary file in the same
  folder and os.replace, so a failing script leaves no image at all and an interrupted one
  never leaves a half-written image.
- Styles: fixed Agg settings (deterministic SVG: svg.hashsalt and metadata fixed) and
  greyscale-readable cycles: every controller / series has a colour, a line style, a marker
  and a hatch.
- FIGURES.md: `write_figures_md(folder, section, entries)` keeps one section per script,
  so paper_figures.py and study_plots.py can both write into the same results folder.
"""

import csv
import hashlib
import io
import json
import math
import os
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# ---------------------------------------------------------------------------------------------
# Fixed settings: the same inputs give byte-identical PNG and SVG files.
plt.rcParams.update({
    "svg.hashsalt": "cdpr-plots",
    "svg.fonttype": "path",
    "figure.dpi": 100,
    "savefig.dpi": 150,
    "font.size": 9,
    "axes.titlesize": 10,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.35,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.3,
    "axes.formatter.use_mathtext": True,
    "hatch.linewidth": 0.8,
    "path.simplify": True,
})
PNG_METADATA = {"Software": "cdpr plots (matplotlib)"}
SVG_METADATA = {"Date": None, "Creator": "cdpr plots (matplotlib)"}
os.environ.setdefault("SOURCE_DATE_EPOCH", "0")

# ---------------------------------------------------------------------------------------------
# Controllers as the paper names them, in the paper's order, with greyscale-readable styles.
CONTROLLER_ORDER = ["joint", "workspace", "idc", "integrated"]
CONTROLLER_NAMES = {
    "joint": "Joint-space PD",
    "workspace": "Workspace PD",
    "idc": "IDC",
    "integrated": "Integrated (cascade)",
}
_CONTROLLER_STYLE = {
    # colour (dark to light when printed in grey), line style, marker, hatch, bar face
    "joint": dict(color="#1b1b1b", linestyle="-", marker="o", hatch="", face="#1b1b1b"),
    "workspace": dict(color="#1f5fa8", linestyle="--", marker="s", hatch="///", face="#6f9fd8"),
    "idc": dict(color="#c2410c", linestyle="-.", marker="^", hatch="xx", face="#f3a66b"),
    "integrated": dict(color="#15803d", linestyle=":", marker="D", hatch="..", face="#e8f5e9"),
}
_EXTRA_STYLES = [
    dict(color="#7e22ce", linestyle=(0, (5, 1, 1, 1, 1, 1)), marker="v", hatch="\\\\\\",
         face="#d8b4fe"),
    dict(color="#854d0e", linestyle=(0, (1, 2)), marker="P", hatch="++", face="#fde68a"),
    dict(color="#0f766e", linestyle=(0, (8, 2)), marker="X", hatch="--", face="#99f6e4"),
]

# Series (e.g. eight cables, three DOFs): colour, line style and marker all differ.
SERIES_COLORS = ["#000000", "#1f5fa8", "#c2410c", "#15803d", "#7e22ce", "#854d0e",
                 "#0f766e", "#be185d", "#4b5563", "#b45309"]
SERIES_LINESTYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1)), (0, (8, 2)),
                     (0, (1, 1)), (0, (3, 1, 1, 1)), (0, (10, 3)), (0, (2, 2))]
SERIES_MARKERS = ["o", "s", "^", "D", "v", "P", "X", "*", "<", ">"]


def controller_name(key):
    """Display name of a controller key (unknown keys are shown as they are)."""
    return CONTROLLER_NAMES.get(key, key)


def controller_sort_key(key):
    return (CONTROLLER_ORDER.index(key), "") if key in CONTROLLER_ORDER else (len(CONTROLLER_ORDER), key)


def controller_style(key):
    if key in _CONTROLLER_STYLE:
        return dict(_CONTROLLER_STYLE[key])
    # unknown controllers: a stable pick from the extra styles
    h = sum(ord(c) for c in key) % len(_EXTRA_STYLES)
    return dict(_EXTRA_STYLES[h])


def series_style(i, markevery=None):
    """Line kwargs for series i: colour, line style and marker all differ between series."""
    kw = dict(color=SERIES_COLORS[i % len(SERIES_COLORS)],
              linestyle=SERIES_LINESTYLES[i % len(SERIES_LINESTYLES)],
              marker=SERIES_MARKERS[i % len(SERIES_MARKERS)], markersize=4,
              markerfacecolor="white" if i % 2 else None)
    if kw["markerfacecolor"] is None:
        del kw["markerfacecolor"]
    if markevery is not None:
        kw["markevery"] = markevery
    return kw


# ---------------------------------------------------------------------------------------------
# Errors and input.
class InputError(Exception):
    """A missing or malformed input: the message names the file (and the column)."""


def display_path(path):
    """The path as given, relative to the working directory when shorter."""
    try:
        rel = os.path.relpath(path)
        return rel if len(rel) < len(path) or not os.path.isabs(path) else path
    except ValueError:
        return path


def require_file(path):
    if not os.path.isfile(path):
        raise InputError(f"{display_path(path)}: file not found")
    return path


def read_csv(path, required=()):
    """Reads a CSV with a header row: returns (columns, {column: [str, ...]}).

    Raises InputError("<file>: missing column '<c>'") for the first missing required column.
    """
    require_file(path)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except (OSError, UnicodeDecodeError, csv.Error) as e:
        raise InputError(f"{display_path(path)}: cannot read CSV ({e})")
    if not rows or not rows[0]:
        raise InputError(f"{display_path(path)}: empty file, expected a header row")
    header = [h.strip() for h in rows[0]]
    for c in required:
        if c not in header:
            raise InputError(f"{display_path(path)}: missing column '{c}'")
    table = {h: [] for h in header}
    for lineno, r in enumerate(rows[1:], start=2):
        if not r:
            continue
        if len(r) != len(header):
            raise InputError(f"{display_path(path)}: line {lineno}: expected {len(header)} "
                             f"fields, got {len(r)}")
        for h, v in zip(header, r):
            table[h].append(v.strip())
    return header, table


def nrows(table):
    return len(next(iter(table.values()))) if table else 0


def to_float(text):
    """CSV number text to float; empty -> nan; accepts nan/inf spellings."""
    if text == "":
        return math.nan
    return float(text)


def floats(table, column, path):
    """A column as a float numpy array; InputError naming file and column if not numeric."""
    if column not in table:
        raise InputError(f"{display_path(path)}: missing column '{column}'")
    try:
        return np.array([to_float(v) for v in table[column]], dtype=float)
    except ValueError:
        bad = next(v for v in table[column] if not _is_float(v))
        raise InputError(f"{display_path(path)}: column '{column}': not a number: '{bad}'")


def _is_float(text):
    try:
        to_float(text)
        return True
    except ValueError:
        return False


def is_numeric_column(values):
    return len(values) > 0 and all(v != "" and _is_float(v) for v in values)


def read_json(path):
    require_file(path)
    try:
        with open(path, encoding="utf-8") as f:
            return json.load(f)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise InputError(f"{display_path(path)}: cannot read JSON ({e})")


def json_field(obj, dotted, path):
    """obj['a']['b'] for 'a.b'; InputError naming the file and the field if absent."""
    cur = obj
    for part in dotted.split("."):
        if not isinstance(cur, dict) or part not in cur:
            raise InputError(f"{display_path(path)}: missing field '{dotted}'")
        cur = cur[part]
    return cur


# ---------------------------------------------------------------------------------------------
# Output: render everything first, then write atomically.
class Outputs:
    """Collects figures as bytes; `commit()` writes them all (temp file + os.replace)."""

    def __init__(self, out_dir):
        self.out_dir = out_dir
        self.files = {}  # name -> bytes, in insertion order
        self.figures = []  # (stem, caption)

    def add(self, fig, stem, caption):
        for ext in ("png", "svg"):
            buf = io.BytesIO()
            fig.savefig(buf, format=ext, metadata=PNG_METADATA if ext == "png" else SVG_METADATA)
            self.files[f"{stem}.{ext}"] = buf.getvalue()
        plt.close(fig)
        self.figures.append((stem, caption))

    def commit(self):
        os.makedirs(self.out_dir, exist_ok=True)
        for name, data in self.files.items():
            write_atomic(os.path.join(self.out_dir, name), data)
        return sorted(self.files)


def write_atomic(path, data):
    """Writes bytes (or str) to path via a temp file in the same folder and os.replace."""
    if isinstance(data, str):
        data = data.encode("utf-8")
    folder = os.path.dirname(os.path.abspath(path))
    fd, tmp = tempfile.mkstemp(prefix="." + os.path.basename(path) + ".", suffix=".tmp",
                               dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise


_BEGIN = "<!-- begin {} -->"
_END = "<!-- end {} -->"


def write_figures_md(folder, section, title, figures):
    """Rewrites <folder>/FIGURES.md keeping other scripts' sections; sections sorted by name.

    figures: [(stem, caption)]; each embeds <stem>.png with the caption and links the SVG.
    """
    path = os.path.join(folder, "FIGURES.md")
    sections = {}
    if os.path.isfile(path):
        with open(path, encoding="utf-8") as f:
            text = f.read()
        pos = 0
        while True:
            b = text.find("<!-- begin ", pos)
            if b < 0:
                break
            name = text[b + len("<!-- begin "):text.find(" -->", b)]
            e = text.find(_END.format(name), b)
            if e < 0:
                break
            e += len(_END.format(name))
            sections[name] = text[b:e]
            pos = e
    if figures:
        lines = [_BEGIN.format(section), f"## {title}", ""]
        for stem, caption in figures:
            lines += [f"![{caption}]({stem}.png)", "",
                      f"*{caption}* ([SVG]({stem}.svg))", ""]
        lines.append(_END.format(section))
        sections[section] = "\n".join(lines)
    else:
        sections.pop(section, None)
    body = ["# Figures", "",
            "Generated by the scripts in plots/ (see plots/README.md); do not edit by hand.", ""]
    for name in sorted(sections):
        body += [sections[name], ""]
    write_atomic(path, "\n".join(body))
    return path


def main_guard(main):
    """Runs main(argv); InputError -> one line on stderr, exit code 2."""
    try:
        rc = main(sys.argv[1:])
    except InputError as e:
        print(f"error: {e}", file=sys.stderr)
        sys.exit(2)
    sys.exit(rc or 0)


# ---------------------------------------------------------------------------------------------
# Geometry.
def quat_to_matrix(qw, qx, qy, qz):
    """Rotation matrix of a (normalised) quaternion w, x, y, z."""
    n = math.sqrt(qw * qw + qx * qx + qy * qy + qz * qz)
    if n == 0:
        return np.eye(3)
    w, x, y, z = qw / n, qx / n, qy / n, qz / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def load_robot(path):
    """Robot JSON: frame half sizes, anchors (m x 3 arrays), tension limits."""
    robot = read_json(path)
    return parse_robot(robot, path)


def study_robot(results):
    """(robot, source) of a study folder, from the inputs the study copied into DIR/inputs/:
    base.json's "robot" (inline, or the name of a copy) and inputs.json's sha256 of the copy.
    A missing or altered input is an InputError naming it; there is no fallback."""
    inputs = os.path.join(results, "inputs")
    base_path = os.path.join(inputs, "base.json")
    base = read_json(require_file(base_path))
    robot = base.get("robot") if isinstance(base, dict) else None
    if isinstance(robot, dict):
        return parse_robot(robot, base_path + " robot"), base_path
    if not isinstance(robot, str):
        raise InputError(f"{display_path(base_path)}: robot: expected the name of a file in "
                         f"{display_path(inputs)} or an inline robot object, got {robot!r}")
    index_path = os.path.join(inputs, "inputs.json")
    index = read_json(require_file(index_path))
    entry = next((e for e in index if isinstance(e, dict) and e.get("copy") == robot), None)
    if entry is None:
        raise InputError(f"{display_path(index_path)}: no entry for the robot {robot!r} of "
                         f"{display_path(base_path)}")
    path = require_file(os.path.join(inputs, robot))
    with open(path, "rb") as f:
        digest = hashlib.sha256(f.read()).hexdigest()
    if digest != entry.get("sha256"):
        raise InputError(f"{display_path(path)}: sha256 {digest[:12]}... differs from "
                         f"{display_path(index_path)}'s {str(entry.get('sha256'))[:12]}...: "
                         "not the robot the study ran")
    return load_robot(path), entry.get("path", path)


def parse_robot(robot, path):
    frame = json_field(robot, "frame", path)
    half = [json_field(frame, k, path) for k in ("half_length_m", "half_width_m", "half_height_m")]
    cables = json_field(robot, "cables", path)
    if not isinstance(cables, list) or not cables:
        raise InputError(f"{display_path(path)}: cables: expected a non-empty array")
    a, b = [], []
    for i, c in enumerate(cables):
        for key, dst in (("frame_anchor_m", a), ("platform_anchor_m", b)):
            v = c.get(key) if isinstance(c, dict) else None
            if not isinstance(v, list) or len(v) != 3:
                raise InputError(
                    f"{display_path(path)}: cable {i + 1} (cables[{i}].{key}): expected 3 numbers"
                )
            dst.append([float(x) for x in v])
    t_min = float(json_field(robot, "tension_N.min", path))
    t_max = float(json_field(robot, "tension_N.max", path))
    return dict(half=np.array(half, dtype=float), a=np.array(a), b=np.array(b),
                t_min=t_min, t_max=t_max, name=robot.get("name", ""))


def decades(values):
    """log10(max/min) of the positive finite values (0 if fewer than two)."""
    v = np.asarray([x for x in values if np.isfinite(x) and x > 0])
    if v.size < 2:
        return 0.0
    return math.log10(v.max() / v.min())


STABILITY_CLASSES = ("stable", "limit_cycle", "diverged")


def run_classes(header, tab, path):
    """The stability class of every row of a runs.csv: its `stability` column (stable,
    limit_cycle, diverged; docs/MODEL.md §Stability) when present, else from the older `status`
    (ok -> stable, diverged -> diverged); "failed" for a run that did not finish."""
    has = "stability" in header
    out = []
    for i, st in enumerate(tab["status"]):
        if st not in ("ok", "diverged"):
            out.append("failed")
        elif has:
            c = tab["stability"][i]
            if c not in STABILITY_CLASSES:
                raise InputError(f"{display_path(path)}: line {i + 2}: column 'stability': "
                                 f"expected one of {', '.join(STABILITY_CLASSES)}, got '{c}'")
            out.append(c)
        else:
            out.append("stable" if st == "ok" else "diverged")
    return out
