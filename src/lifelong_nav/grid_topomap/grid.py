"""Reading grid_to_topomap's inputs (docs/grid_topomap.md, "Input"): a map_server grid (YAML + PGM/PNG) exactly as
map_server reads it, as a Grid of free / occupied / unknown cells with the pixel <-> map frame transform, and a
places file. Every refusal is a GridError naming the file and the reason.
"""

import io
import math
import os

import numpy as np

from lifelong_nav.grid_topomap.params import MIN_PLACE_GAP, NAME_RE


class GridError(ValueError):
    """A grid, places file or request the tool refuses; the message names the file and the reason."""


def _finite_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


class Grid(object):
    """A map_server grid: ``free``, ``occupied``, ``unknown`` (bool H x W, row 0 = top), resolution, origin."""

    def __init__(self, free, occupied, resolution, origin=(0.0, 0.0, 0.0), source="<grid>", image=None):
        self.free = np.asarray(free, dtype=bool)
        self.occupied = np.asarray(occupied, dtype=bool) & ~self.free
        self.unknown = ~(self.free | self.occupied)
        self.res = float(resolution)
        self.origin = tuple(float(v) for v in origin)
        self.source = source
        self.image = image  # path of the image file (for the error messages and the inputs list)
        self.H, self.W = self.free.shape
        self._c, self._s = math.cos(self.origin[2]), math.sin(self.origin[2])

    def to_xy(self, r, c):
        """Map frame point (metres) of continuous pixel coordinates (row, column; centres at integers)."""
        lx = (np.asarray(c, dtype=float) + 0.5) * self.res
        ly = (self.H - np.asarray(r, dtype=float) - 0.5) * self.res
        return (self.origin[0] + self._c * lx - self._s * ly, self.origin[1] + self._s * lx + self._c * ly)

    def to_rc(self, x, y):
        dx, dy = x - self.origin[0], y - self.origin[1]
        lx, ly = self._c * dx + self._s * dy, -self._s * dx + self._c * dy
        return (self.H - ly / self.res - 0.5, lx / self.res - 0.5)


def grid_from_values(p, resolution, origin=(0.0, 0.0, 0.0), occupied_thresh=0.65, free_thresh=0.196,
                     source="<grid>", unknown=None):
    """Grid from occupancy probabilities p in [0, 1] (H x W; row 0 = top) with map_server's thresholds."""
    p = np.asarray(p, dtype=float)
    free = p < free_thresh
    occ = p > occupied_thresh
    if unknown is not None:
        free &= ~unknown
        occ &= ~unknown
    return Grid(free, occ, resolution, origin, source)


def _image_values(data, path, mode, negate):
    """(p, unknown-mask or None) of image bytes as map_server reads them."""
    from PIL import Image
    try:
        im = Image.open(io.BytesIO(data))
        im.load()
    except Exception as exc:  # PIL raises many types for bad files
        raise GridError("%s: not a readable PGM or PNG image (%s)" % (path, str(exc).split("\n")[0]))
    if im.width < 2 or im.height < 2:
        raise GridError("%s: image of %d x %d pixels is too small for a map" % (path, im.width, im.height))
    alpha = None
    if im.mode in ("I;16", "I;16B", "I;16L", "I"):
        a = np.asarray(im, dtype=np.float64)
        top = 65535.0 if a.max() > 255 else 255.0
        colour = a * (255.0 / top)
    else:
        if im.mode in ("LA", "RGBA", "PA") or (im.mode == "P" and "transparency" in im.info):
            im = im.convert("RGBA")
            a = np.asarray(im, dtype=np.float64)
            alpha = a[..., 3]
            colour = a[..., :3].mean(axis=2)
        elif im.mode == "L":
            colour = np.asarray(im, dtype=np.float64)
        elif im.mode == "1":
            colour = np.asarray(im.convert("L"), dtype=np.float64)
        else:
            colour = np.asarray(im.convert("RGB"), dtype=np.float64).mean(axis=2)
    if negate:
        colour = 255.0 - colour
    unknown = None
    if mode == "raw":
        p = colour / 100.0  # raw: the value is the occupancy in percent; above 100 (255 = -1) is unknown
        unknown = colour > 100.0
    else:
        p = (255.0 - colour) / 255.0
        if mode == "scale" and alpha is not None:
            unknown = alpha < 255.0
    return p, unknown


def _read_yaml(path, label):
    """The YAML document of `path` (a file read within read_input's limits); GridError naming it and the reason."""
    import yaml
    from lifelong_nav.files import FileError, read_input
    try:
        text = read_input(path, label, GridError)
    except FileError as exc:
        raise GridError(str(exc))
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise GridError("%s: not YAML (%s)" % (path, " ".join(str(exc).split())[:120]))


def load_grid(yaml_path):
    """Read a map_server YAML and its image; GridError naming the file and the reason."""
    from lifelong_nav.files import FileError, read_input
    doc = _read_yaml(yaml_path, "grid YAML")
    if not isinstance(doc, dict):
        raise GridError("%s: not a map_server map YAML (expected a mapping with image, resolution, origin)" % yaml_path)
    for key in ("image", "resolution", "origin"):
        if key not in doc:
            raise GridError("%s: missing '%s'" % (yaml_path, key))
    image = doc["image"]
    if not isinstance(image, str) or not image:
        raise GridError("%s: 'image' must be a file name, got %r" % (yaml_path, image))
    res = doc["resolution"]
    if not _finite_number(res) or res <= 0:
        raise GridError("%s: 'resolution' must be a finite number > 0, got %r" % (yaml_path, res))
    origin = doc["origin"]
    if not isinstance(origin, list) or len(origin) != 3 or not all(_finite_number(v) for v in origin):
        raise GridError("%s: 'origin' must be [x, y, yaw] of finite numbers, got %r" % (yaml_path, origin))
    occ_t = doc.get("occupied_thresh", 0.65)
    free_t = doc.get("free_thresh", 0.196)
    for key, v in (("occupied_thresh", occ_t), ("free_thresh", free_t)):
        if not _finite_number(v) or not 0.0 <= v <= 1.0:
            raise GridError("%s: '%s' must be a number in [0, 1], got %r" % (yaml_path, key, v))
    if free_t > occ_t:
        raise GridError("%s: free_thresh %g is above occupied_thresh %g" % (yaml_path, free_t, occ_t))
    negate = doc.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise GridError("%s: 'negate' must be 0 or 1, got %r" % (yaml_path, negate))
    mode = doc.get("mode", "trinary")
    if mode not in ("trinary", "scale", "raw"):
        raise GridError("%s: 'mode' must be trinary, scale or raw, got %r" % (yaml_path, mode))
    img_path = image if os.path.isabs(image) else os.path.join(os.path.dirname(os.path.abspath(yaml_path)), image)
    try:
        data = read_input(img_path, "map image", GridError)
    except FileError as exc:
        raise GridError("%s: image: %s" % (yaml_path, exc))
    except GridError as exc:
        raise GridError("%s: image: %s" % (yaml_path, exc))
    try:
        p, unknown = _image_values(data, img_path, mode, bool(negate))
    except GridError as exc:
        raise GridError("%s: image does not match: %s" % (yaml_path, exc))
    g = grid_from_values(p, float(res), [float(v) for v in origin], occ_t, free_t, yaml_path, unknown)
    g.image = img_path
    if not g.free.any():
        raise GridError("%s: no free space (no pixel below free_thresh %g in %s)" % (yaml_path, free_t, image))
    return g


def load_places(path):
    """[(name, x, y)] of a places file ``places: [{name, x, y}, ...]``; GridError naming the file and the entry."""
    doc = _read_yaml(path, "places file")
    if not isinstance(doc, dict) or set(doc) != {"places"} or not isinstance(doc["places"], list):
        raise GridError("%s: a places file is one key 'places:' with a list of {name, x, y}" % path)
    if not doc["places"]:
        raise GridError("%s: 'places' is empty" % path)
    out, seen = [], set()
    for i, e in enumerate(doc["places"]):
        if not isinstance(e, dict):
            raise GridError("%s: places[%d] is not a mapping {name, x, y}" % (path, i))
        extra = sorted(str(k) for k in e if k not in ("name", "x", "y", "yaw"))
        if extra:
            raise GridError("%s: places[%d]: unknown key '%s' (allowed: name, x, y, yaw)" % (path, i, extra[0]))
        for k in ("name", "x", "y"):
            if k not in e:
                raise GridError("%s: places[%d]: missing '%s'" % (path, i, k))
        name = e["name"]
        if not isinstance(name, str) or not NAME_RE.match(name) or name == "U":
            raise GridError("%s: places[%d]: name %r is not a map node name (1-255 of [A-Za-z0-9_], not U)"
                            % (path, i, name))
        if name in seen:
            raise GridError("%s: places[%d]: place '%s' is named twice" % (path, i, name))
        seen.add(name)
        for k in ("x", "y"):
            if not _finite_number(e[k]):
                raise GridError("%s: place '%s': %s must be a finite number, got %r" % (path, name, k, e[k]))
        if "yaw" in e and not _finite_number(e["yaw"]):
            raise GridError("%s: place '%s': yaw must be a finite number, got %r" % (path, name, e["yaw"]))
        out.append((name, float(e["x"]), float(e["y"])))
    for i, (a, ax, ay) in enumerate(out):  # two nodes on one spot would make an edge of no length
        for b, bx, by in out[:i]:
            if math.hypot(ax - bx, ay - by) < MIN_PLACE_GAP:
                raise GridError("%s: places '%s' and '%s' are %.3f m apart; they must be at least %g m apart"
                                % (path, b, a, math.hypot(ax - bx, ay - by), MIN_PLACE_GAP))
    return out
