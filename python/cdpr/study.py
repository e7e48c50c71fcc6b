"""Studies: a spec (path or dict) expanded into runs, run in parallel and tabled.

    tables = cdpr.study.run("studies/paper.json", out="/tmp/paper", threads=2)
    tables["norms"]["rms_position_m"]

A dict spec's relative paths ("base": {"robot": ...}) resolve against base_dir.
"""

import csv as _csv
import json as _json
import os as _os
import tempfile as _tempfile

from . import _cdpr



def _column(values):
    import numpy as np

    try:
        return np.array([float(v) if v != "" else np.nan for v in values], dtype=np.float64)
    except ValueError:
        return np.array(values, dtype=object)


def read_tables(out_dir):
    """The CSV tables of a study folder: name -> {column -> numpy array} (float64 where every
    entry is a number, else str objects), or pandas DataFrames when pandas is importable."""
    try:
        import pandas as pd
    except ImportError:
        pd = None
    tables = {}
    for name in sorted(_os.listdir(out_dir)):
        stem, ext = _os.path.splitext(name)
        if ext != ".csv":
            continue
        path = _os.path.join(out_dir, name)
        if pd is not None:
            tables[stem] = pd.read_csv(path)
            continue
        with open(path, newline="") as f:
            rows = list(_csv.reader(f))
        if not rows:
            continue
        header, body = rows[0], rows[1:]
        tables[stem] = {h: _column([r[k] if k < len(r) else "" for r in body])
                        for k, h in enumerate(header)}
    return tables


def run(spec, out=None, threads=0, *, fresh=False, progress=False, base_dir=None):
    """Runs a study spec (a path, or a dict of the same schema) into `out` (default
    cdpr-out/<name>), with `threads` OpenMP threads (0: all) and the GIL released, resuming
    from the folder's journal unless fresh. Returns the tables (see read_tables).
    Raises KeyboardInterrupt if interrupted (SIGINT), ConfigError on a bad spec."""
    if isinstance(spec, dict):
        text = _json.dumps(spec, allow_nan=False)
        folder = _os.fspath(base_dir) if base_dir is not None else _os.getcwd()
        fd, path = _tempfile.mkstemp(prefix=".cdpr-spec-", suffix=".json", dir=folder)
        try:
            with _os.fdopen(fd, "w") as f:
                f.write(text)
            code, out_dir, _, _ = _cdpr._run_study(path, "<dict>", out or "", threads, fresh,
                                                   progress)
        finally:
            _os.unlink(path)
    elif isinstance(spec, (str, _os.PathLike)):
        code, out_dir, _, _ = _cdpr._run_study(_os.fspath(spec), "", _os.fspath(out or ""),
                                               threads, fresh, progress)
    else:
        raise TypeError(f"study.run: expected a path or a dict, got {type(spec).__name__}")
    if code == 130:
        raise KeyboardInterrupt("study interrupted; run it again to resume")
    if code != 0:
        raise RuntimeError(f"study: runner exited with status {code}")
    return read_tables(out_dir)
