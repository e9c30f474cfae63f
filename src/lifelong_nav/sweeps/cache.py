"""Run keys and the run cache (docs/sweeps.md, "The run cache"): a run's key is the SHA-256 of its tool, build,
options and input contents; CACHE/<key[:2]>/<key>/ holds its record and output files, record.json last.
"""

import hashlib
import json
import os

from lifelong_nav.sweeps.outputs import write_atomic
from lifelong_nav.sweeps.worker import OUTPUT_FILES

KEY_VERSION = 1                               # bump when the runner changes what a key means


def _sha256(data):
    return hashlib.sha256(data).hexdigest()


def run_key(tool, build, options, input_digests):
    """The run's key: its tool and build, its non-file options and the contents (SHA-256) of its input files."""
    doc = {"v": KEY_VERSION, "tool": tool, "build": build,
           "options": [[k, v] for k, v in sorted(options.items()) if not isinstance(v, dict)],
           "inputs": dict(sorted(input_digests.items()))}
    return _sha256(json.dumps(doc, sort_keys=True, separators=(",", ":")).encode())


class RunCache(object):
    """CACHE/<key[:2]>/<key>/: record.json (written last, atomically) and the output files out.model, log.csv,
    curve.csv, stderr.txt (each atomically). A run is cached when its record.json says status ok."""

    def __init__(self, path):
        self.path = os.path.abspath(path)
        os.makedirs(self.path, exist_ok=True)

    def dir(self, key):
        return os.path.join(self.path, key[:2], key)

    def lookup(self, key):
        p = os.path.join(self.dir(key), "record.json")
        try:
            with open(p) as f:
                rec = json.load(f)
        except (OSError, ValueError):
            return None
        if rec.get("status") != "ok" or rec.get("key") != key:
            return None
        for role in rec.get("files", ()):
            if not os.path.exists(os.path.join(self.dir(key), OUTPUT_FILES[role])):
                return None
        return rec

    def store(self, key, record, files):
        d = self.dir(key)
        for role, data in files.items():
            write_atomic(os.path.join(d, OUTPUT_FILES[role]), data)
        write_atomic(os.path.join(d, "stderr.txt"), record.get("stderr") or "")
        rec = dict(record, files=sorted(files), key=key)
        write_atomic(os.path.join(d, "record.json"), json.dumps(rec, indent=1, sort_keys=True))
        return rec

    def file(self, key, role):
        return os.path.join(self.dir(key), OUTPUT_FILES[role])
