"""The per-run cache: one JSON file per finished run, keyed by what the run depends on.

A rerun with the same ``--out`` reuses every run whose inputs are unchanged. Files are
written atomically (temporary file, then rename), so an interrupt keeps every finished run.
"""

import hashlib
import json
import os
import pathlib

from .worker import METRICS_VERSION, core_fingerprint


def _preset_text(preset):
    from ..presets import preset_names, preset_text

    if preset in preset_names():
        return preset_text(preset)
    p = pathlib.Path(str(preset))
    return p.read_text(encoding="utf-8") if p.exists() else str(preset)


def key_context():
    """What a cache key depends on besides the run spec: ``metrics`` version and ``core`` fingerprint."""
    return {"metrics": METRICS_VERSION, "core": core_fingerprint()}


def spec_key(spec, context=None, _texts=None):
    """Cache key of a run spec (20 hex digits): hash of the spec, its preset's text and the context.

    Parameters
    ----------
    spec : dict
    context : dict, optional
        :func:`key_context` (computed when None).
    _texts : dict, optional
        Preset text hashes by preset name, reused across calls.
    """
    context = key_context() if context is None else context
    preset = spec["preset"]
    texts = {} if _texts is None else _texts
    if preset not in texts:
        texts[preset] = hashlib.sha256(_preset_text(preset).encode()).hexdigest()
    text_hash = texts[preset]
    blob = json.dumps({"spec": spec, "preset_sha": text_hash, **context}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:20]


class RunCache:
    """One JSON file per finished run under ``directory``.

    Parameters
    ----------
    directory : str or pathlib.Path
        Folder of the run files (created).
    """

    def __init__(self, directory):
        self.dir = pathlib.Path(directory)
        self.dir.mkdir(parents=True, exist_ok=True)

    def _path(self, key):
        return self.dir / f"{key}.json"

    def get(self, key):
        """The stored result of a key, or None (also for an unreadable file).

        Parameters
        ----------
        key : str
        """
        p = self._path(key)
        try:
            return json.loads(p.read_text())["result"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def put(self, key, spec, result):
        """Store a finished run atomically.

        Parameters
        ----------
        key : str
        spec, result : dict
        """
        p = self._path(key)
        tmp = p.with_name(f".{p.name}.{os.getpid()}.tmp")
        tmp.write_text(json.dumps({"key": key, "spec": spec, "result": result}))
        os.replace(tmp, p)

    def __len__(self):
        return sum(1 for _ in self.dir.glob("*.json"))
