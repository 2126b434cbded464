"""Saccade's engine from Python: event recordings of every format Saccade reads
as NumPy arrays (zero-copy views of the memory-mapped native cache), the
writers, the paper pipelines (time to collision, detection), COCO evaluation
and the scenario generator, with the results and messages of ``saccade-cli``.

    import saccade
    rec = saccade.open("recording.raw")
    ev = rec.events(t0_us=1_000_000, t1_us=1_050_000)   # structured array t, x, y, p
    est = saccade.ttc(rec, method="ettc", box=(96, 97, 350, 251))

Errors raise ``saccade.Error`` subclasses: ``BadInput`` for a damaged or
unreadable file (saccade-cli's exit code 3), ``NotFound``, ``InvalidArgument``.
"""

import csv as _csv
import json as _json
import os as _os
import subprocess as _subprocess
import tempfile as _tempfile

import numpy as _np

from . import _saccade
from ._saccade import BadInput, Error, InvalidArgument, NotFound, Recording, event_dtype, representations

__all__ = ["open", "write", "Annotations", "ttc", "detect", "eval_coco", "demo", "cli", "Recording", "event_dtype",
           "representations", "Error", "BadInput", "NotFound", "InvalidArgument"]


class Frames:
    """A recording's RGB frames: len(), .times (int64 us), [i] or .frame(i) as an array."""

    def __init__(self, recording):
        self._rec = recording

    def __len__(self):
        return self._rec.frame_count()

    @property
    def times(self):
        return self._rec.frame_times()

    def frame(self, index):
        return self._rec.frame(index)

    def __getitem__(self, index):
        if index < 0:
            index += len(self)
        return self._rec.frame(index)


Recording.frames = property(lambda self: Frames(self), doc="The RGB frames (empty without)")
Recording.slice = lambda self, t0_us, t1_us: self.events(t0_us, t1_us)
Recording.slice.__doc__ = "Events in [t0_us, t1_us) (a view, as events())"

# open() shadows the builtin inside this module: keep it for our own files.
_builtin_open = open


def open(path, **read_options):  # noqa: A001 - the module's verb, as saccade-cli's
    """Opens a recording or a session (any format and read option saccade-cli
    takes: format, columns, separator, header, time_unit, subpixel, size="WxH",
    salvage; cache=False decodes into memory, cache_dir=... picks the cache
    folder). The first open of a file decodes it into the native cache; later
    opens map it."""
    return _saccade.open(_os.fspath(path), read_options)


def write(path, events, width, height, encoding="evt2", compression="none"):
    """Writes events (a structured array with fields t, x, y, p, time-sorted) to
    .csv, .h5 / .hdf5 (compression none, gzip, lz4, zstd) or .raw (encoding evt2
    or evt3), by the extension of ``path``."""
    _saccade.write(_os.fspath(path), _np.asarray(events), int(width), int(height), encoding, compression)


_CLI = _os.path.join(_os.path.dirname(_os.path.abspath(__file__)), "saccade-cli")


def cli(*args):
    """Runs ``saccade-cli ARGS`` (the one built with this module, as a child
    process: Ctrl-C stops it at once; in this process when it is not there);
    returns its standard output. A failure raises the Error subclass of its exit
    code with its message."""
    args = [str(a) for a in args]
    if _os.access(_CLI, _os.X_OK):
        done = _subprocess.run([_CLI] + args, capture_output=True, text=True, stdin=_subprocess.DEVNULL)
        rc, out, err = done.returncode, done.stdout, done.stderr
    else:
        rc, out, err = _saccade.run_cli(args)
    if rc != 0:
        kind = {2: InvalidArgument, 3: BadInput}.get(rc, Error)
        raise kind(err.strip().replace("saccade-cli ", "", 1) or "saccade-cli exited with %d" % rc)
    return out


class _Input:
    """A recording, a path, or an events array (written to a temporary HDF5 file
    for the CLI; width and height are then needed)."""

    def __init__(self, recording, width=None, height=None):
        self.tmp = None
        if isinstance(recording, Recording):
            self.path = recording.path
        elif isinstance(recording, _np.ndarray):
            if width is None or height is None:
                raise InvalidArgument("an events array needs width= and height=")
            fd, self.tmp = _tempfile.mkstemp(suffix=".h5")
            _os.close(fd)
            write(self.tmp, recording, width, height)
            self.path = self.tmp
        else:
            self.path = _os.fspath(recording)

    def __enter__(self):
        return self.path

    def __exit__(self, *exc):
        if self.tmp:
            _os.unlink(self.tmp)


def _options(options):
    """keyword=value as saccade-cli options: --keyword-name value; True is a flag."""
    args = []
    for key, value in options.items():
        if value is None or value is False:
            continue
        flag = "--" + key.replace("_", "-")
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args += [flag, ",".join(str(v) for v in value)]
        else:
            args += [flag, str(value)]
    return args


_ESTIMATE_FIELDS = [("t_us", "<i8"), ("ttc_s", "<f8"), ("a_x", "<f8"), ("a_y", "<f8"), ("a_z", "<f8"),
                    ("iwe_contrast", "<f8"), ("n_events", "<i8"), ("runtime_ms", "<f8"), ("valid", "?"),
                    ("fallback_ttc_s", "<f8"), ("reason", "O")]


def _read_estimates(path):
    rows = []
    with _builtin_open(path, newline="") as f:
        for r in _csv.DictReader(f):
            def num(k, cast=float):
                v = r.get(k, "")
                return cast(v) if v not in ("", None) else (_np.nan if cast is float else 0)
            rows.append((num("t_us", int), num("ttc_s"), num("a_x"), num("a_y"), num("a_z"), num("iwe_contrast"),
                         num("n_events", int), num("runtime_ms"), r.get("valid", "") in ("1", "true", "True"),
                         num("fallback_ttc_s"), r.get("reason", "")))
    return _np.array(rows, dtype=_ESTIMATE_FIELDS)


def ttc(recording, method="ettc", box=None, single=False, batches_us=None, width=None, height=None, **options):
    """Time to collision, as ``saccade-cli ttc --json`` computes it: the same
    fields (a dict), plus, for a run over the sequence, ``estimates_table``: every
    estimate as a structured array (t_us, ttc_s, a_x, a_y, a_z, iwe_contrast,
    n_events, runtime_ms, valid, fallback_ttc_s, reason). ``box`` is
    (x0, y0, x1, y1) in event pixels; other options as the CLI's
    (from_=..., to=..., events_per_estimate=..., gt_divergence=..., ...).
    ``recording`` may also be a path, or an events array with width= and height=."""
    with _Input(recording, width, height) as path:
        return _ttc(path, method, box, single, batches_us, options)


def _ttc(path, method, box, single, batches_us, options):
    args = ["ttc", path, "--json", "--method", method]
    if box is not None:
        args += ["--box", ",".join(str(v) for v in box)]
    if single:
        args.append("--single")
    if batches_us is not None:
        args += ["--batches-us", str(int(batches_us))]
    if "from_" in options:
        options["from"] = options.pop("from_")
    args += _options(options)
    table = None
    if not single and batches_us is None and method != "all":
        fd, table = _tempfile.mkstemp(suffix=".csv")
        _os.close(fd)
        args += ["--csv", table]
    try:
        result = _json.loads(cli(*args))
        if table is not None and isinstance(result, dict):
            result["estimates_table"] = _read_estimates(table)
        return result
    finally:
        if table is not None:
            _os.unlink(table)


def detect(recording, method="dbscan", width=None, height=None, **options):
    """Detection as ``saccade-cli detect --json`` reports it (a dict); a
    recording, a path, or an events array with width= and height=."""
    with _Input(recording, width, height) as path:
        return _json.loads(cli("detect", path, "--json", "--method", method, *_options(options)))


def eval_coco(gt, dt, iou=None, max_dets=None, **options):
    """COCO bounding-box evaluation exactly as ``saccade-cli eval coco --json``
    (pycocotools' 12 statistics and AP per IoU). ``gt`` / ``dt``: files (COCO
    JSON, boxes CSV / NPY); ``iou`` "0.5:0.05:0.95" or a list; ``max_dets`` a list."""
    args = ["eval", "coco", "--gt", _os.fspath(gt), "--dt", _os.fspath(dt), "--json"]
    if iou is not None:
        args += ["--iou", iou if isinstance(iou, str) else ",".join(str(v) for v in iou)]
    if max_dets is not None:
        args += ["--max-dets", ",".join(str(v) for v in max_dets)]
    return _json.loads(cli(*args, *_options(options)))


def demo(scenario, out_dir, seed=1, duration_s=None, **options):
    """Generates a scenario (saccade-cli demo) into ``out_dir`` and opens it.
    Scenario options as keywords: demo("slider", d, speed_mm_s=500)."""
    args = ["demo", scenario, "-o", _os.fspath(out_dir), "--seed", str(seed)]
    if duration_s is not None:
        args += ["--duration-s", str(duration_s)]
    for key, value in options.items():
        args += ["--option", "%s=%s" % (key, value)]
    cli(*args)
    return open(_os.path.join(_os.fspath(out_dir), "session.saccade"))


class Annotations:
    """Bounding-box annotations (labels, cameras, objects with keyframes) in
    Saccade's model, read from and written to every format Saccade knows
    (saccade, coco, cvat-video, yolo, mot, npy, csv). ``document`` is Saccade's
    JSON document as a dict; ``notes`` says what an import assumed."""

    def __init__(self, document, notes=()):
        self.document = document
        self.notes = list(notes)

    @classmethod
    def load(cls, path, format="auto", camera=""):
        text, notes = _saccade.load_annotations(_os.fspath(path), format, camera)
        return cls(_json.loads(text), notes)

    def save(self, path, format="saccade", camera="", width=0, height=0):
        """Writes the annotations; returns what the format could not hold."""
        return _saccade.save_annotations(_json.dumps(self.document), _os.fspath(path), format, camera, width, height)

    @property
    def labels(self):
        return [l["name"] for l in self.document.get("labels", [])]

    @property
    def objects(self):
        return self.document.get("objects", [])

    def __iter__(self):
        return iter(self.objects)

    def __len__(self):
        return len(self.objects)

    def boxes(self):
        """Every keyframe's box: (object id, label, camera, t_us, x, y, w, h, outside)."""
        for o in self.objects:
            for k in o.get("keyframes", []):
                x, y, w, h = k["box"]
                yield (o.get("id"), o.get("label"), o.get("camera"), k.get("t_us"), x, y, w, h, k.get("outside", False))
