"""grid_to_topomap (docs/grid_topomap.md): small synthetic occupancy grids whose graphs are known, and every refusal.

The graph maps are checked here against the graph-map rules directly (networkx) and their clearance against the grid
by brute force (distance from sampled points of every node and segment to every blocked cell square), independently
of the tool's own clearance field.
"""
import importlib.machinery
import importlib.util
import json
import math
import os
import sys

import networkx as nx
import numpy as np
import pytest
import yaml
from PIL import Image

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav.cli import run  # noqa: E402

RES = 0.05
FREE, OCC, UNK = 254, 0, 205


def _tool():
    loader = importlib.machinery.SourceFileLoader("grid_to_topomap_tool", os.path.join(REPO, "scripts", "grid_to_topomap"))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    mod = importlib.util.module_from_spec(spec)
    loader.exec_module(mod)
    return mod


TOOL = _tool()


def canvas(w_m, h_m, fill=UNK):
    return np.full((int(round(h_m / RES)), int(round(w_m / RES))), fill, dtype=np.uint8)


def rect(img, x0, y0, x1, y1, value=FREE):
    """Fill the map-frame rectangle [x0, x1] x [y0, y1] (metres, origin at the bottom-left corner, y up)."""
    H = img.shape[0]
    c0, c1 = int(round(x0 / RES)), int(round(x1 / RES))
    r0, r1 = H - int(round(y1 / RES)), H - int(round(y0 / RES))
    img[r0:r1, c0:c1] = value


def walls_around_free(img):
    """Occupied cells on every unknown cell that touches free space (what a SLAM map shows at a wall)."""
    free = img == FREE
    pad = np.pad(free, 1)
    near = np.zeros_like(free)
    for dr in (-1, 0, 1):
        for dc in (-1, 0, 1):
            near |= pad[1 + dr:1 + dr + free.shape[0], 1 + dc:1 + dc + free.shape[1]]
    img[near & ~free] = OCC
    return img


def write_grid(folder, img, name="g", res=RES, ext="pgm", extra=None):
    path = os.path.join(str(folder), name + ".yaml")
    Image.fromarray(img).save(os.path.join(str(folder), name + "." + ext))
    doc = {"image": name + "." + ext, "resolution": res, "origin": [0.0, 0.0, 0.0], "negate": 0,
           "occupied_thresh": 0.65, "free_thresh": 0.196}
    doc.update(extra or {})
    with open(path, "w") as f:
        yaml.safe_dump(doc, f)
    return path


def write_places(folder, places, name="places.yaml"):
    path = os.path.join(str(folder), name)
    with open(path, "w") as f:
        yaml.safe_dump({"places": [{"name": n, "x": x, "y": y} for n, x, y in places]}, f)
    return path


def tool(args, capsys):
    try:
        code = run(TOOL.PROG, TOOL.main, [str(a) for a in args])
    except SystemExit as exc:  # a bad argument: argparse exits 2 with one line
        code = exc.code
    out, err = capsys.readouterr()
    result = json.loads(out.strip().splitlines()[-1]) if code == 0 else None
    return code, result, err


def graph_of(map_path):
    """networkx Graph of a written graph map, checked against the graph-map rules."""
    doc = yaml.safe_load(open(map_path))
    assert set(doc) == {"name", "frame_id", "world", "nodes", "links"}
    names = [n["name"] for n in doc["nodes"]]
    assert len(set(names)) == len(names)
    assert all(len(n) <= 255 and n.replace("_", "a").isalnum() and n.isascii() and n != "U" for n in names)
    kinds = [n["kind"] for n in doc["nodes"]]
    assert kinds.count("home") == 1 and kinds[0] == "home" and "destination" in kinds
    G = nx.Graph()
    for n in doc["nodes"]:
        assert set(n) == {"name", "kind", "x", "y"} and all(math.isfinite(n[k]) for k in ("x", "y"))
        G.add_node(n["name"], kind=n["kind"], x=n["x"], y=n["y"])
    for e in doc["links"]:
        assert set(e) <= {"from", "to", "via"}
        a, b = e["from"], e["to"]
        assert a != b and a in G and b in G and not G.has_edge(a, b), e
        via = e.get("via", [])
        assert all(len(p) == 2 and all(math.isfinite(v) for v in p) for p in via)
        pts = [(G.nodes[a]["x"], G.nodes[a]["y"])] + [tuple(p) for p in via] + [(G.nodes[b]["x"], G.nodes[b]["y"])]
        G.add_edge(a, b, pts=pts, length=sum(math.dist(p, q) for p, q in zip(pts, pts[1:])))
    assert nx.is_connected(G)
    assert max(d for _, d in G.degree()) <= 8
    assert os.path.isfile(os.path.join(os.path.dirname(map_path), doc["world"]))
    return G


def clearance_violations(G, img, radius):
    """Sampled points (nodes and every 2 cm of every segment) closer than radius to a blocked cell square."""
    H = img.shape[0]
    rows, cols = np.nonzero(img != FREE)
    cx, cy = (cols + 0.5) * RES, (H - rows - 0.5) * RES
    pts = [(d["x"], d["y"]) for _, d in G.nodes(data=True)]
    for _, _, d in G.edges(data=True):
        for p, q in zip(d["pts"], d["pts"][1:]):
            n = max(2, int(math.dist(p, q) / 0.02) + 1)
            pts += [(p[0] + (q[0] - p[0]) * t, p[1] + (q[1] - p[1]) * t) for t in np.linspace(0, 1, n)]
    bad = []
    for x, y in pts:
        dx = np.maximum(np.abs(cx - x) - RES / 2, 0)
        dy = np.maximum(np.abs(cy - y) - RES / 2, 0)
        if np.hypot(dx, dy).min() < radius or not (0 < x < img.shape[1] * RES and 0 < y < H * RES):
            bad.append((x, y))
    return bad


def check_map(tmp_path, img, radius=0.105):
    G = graph_of(str(tmp_path / "m.yaml"))
    assert clearance_violations(G, img, radius) == []
    return G


def extract_with_places(tmp_path, img, places, home, capsys, grid=None):
    """grid_to_topomap on img (or the grid file given) with these places and Home, which must succeed: its JSON and
    the map's graph, checked against img by check_map."""
    args = [grid or write_grid(tmp_path, img), "--out", tmp_path / "m.yaml",
            "--places", write_places(tmp_path, places), "--home", home]
    code, res, err = tool(args, capsys)
    assert code == 0, err
    return res, check_map(tmp_path, img)


# -- known graphs --------------------------------------------------------------------------------------------------

def test_ring_corridor_is_one_cycle(tmp_path, capsys):
    img = canvas(12, 12)
    rect(img, 1, 1, 11, 11)
    rect(img, 2.2, 2.2, 9.8, 9.8, UNK)
    walls_around_free(img)
    code, res, err = tool([write_grid(tmp_path, img), "--out", tmp_path / "m.yaml", "--destinations", "2"], capsys)
    assert code == 0, err
    G = check_map(tmp_path, img)
    assert res["cycles"] == 1 == G.number_of_edges() - G.number_of_nodes() + 1
    assert res["nodes"] == G.number_of_nodes() and res["edges"] == G.number_of_edges()
    assert "origin" in err  # Home is said on stderr
    # the ring goes round the block: its edges span the whole ring
    xs = [p[0] for _, _, d in G.edges(data=True) for p in d["pts"]]
    assert min(xs) < 2.0 and max(xs) > 10.0


T_PLACES = [("West", 1.8, 6.7), ("East", 12.2, 6.7), ("South", 7.0, 1.8)]  # the T's three ends (t_grid)


def t_grid():
    img = canvas(14, 9)
    rect(img, 1, 6, 13, 7.4)  # the bar of the T, 1.4 m wide
    rect(img, 6.3, 1, 7.7, 7.4)  # the stem
    return walls_around_free(img)


def test_t_junction(tmp_path, capsys):
    img = t_grid()
    res, G = extract_with_places(tmp_path, img, T_PLACES, "South", capsys)
    assert res["cycles"] == 0
    leaves = sorted(n for n, d in G.degree() if d == 1)
    junctions = [n for n, d in G.degree() if d >= 3]
    assert leaves == ["East", "South", "West"]
    assert len(junctions) == 1
    j = G.nodes[junctions[0]]
    assert abs(j["x"] - 7.0) < 0.5 and abs(j["y"] - 6.7) < 0.5
    assert G.nodes["South"]["kind"] == "home" and G.nodes["West"]["kind"] == "destination"
    assert res["places"] == {"West": 0.0, "East": 0.0, "South": 0.0}
    for name, x, y in T_PLACES:
        assert math.dist((G.nodes[name]["x"], G.nodes[name]["y"]), (x, y)) <= 0.05
    # routes along the straight bar are straight: West-East route length = their distance
    assert nx.dijkstra_path_length(G, "West", "East", weight="length") < 1.02 * 10.4
    for f in ("m.yaml", "m_world.yaml", "m.png"):
        assert (tmp_path / f).is_file()
    # deterministic: the same input gives the same bytes
    code, _, err = tool([tmp_path / "g.yaml", "--out", tmp_path / "again.yaml", "--places", tmp_path / "places.yaml",
                         "--home", "South"], capsys)
    assert code == 0, err
    text = (tmp_path / "m.yaml").read_text().replace("name: m\n", "")
    assert (tmp_path / "again.yaml").read_text().replace("name: again\n", "").replace("again_world", "m_world") == text
    assert (tmp_path / "again_world.yaml").read_text().replace("again", "m") == (tmp_path / "m_world.yaml").read_text()
    world = yaml.safe_load(open(tmp_path / "m_world.yaml"))
    assert world["robot"]["x"] == pytest.approx(7.0, abs=0.06) and world["walls"]
    boxes = [(w["x"], w["y"], w["length"], w["thickness"], w["yaw"]) for w in world["walls"]]
    # every occupied cell is inside a wall box
    H = img.shape[0]
    for r, c in np.argwhere(img == OCC):
        x, y = (c + 0.5) * RES, (H - r - 0.5) * RES
        assert any(inside(b, x, y) for b in boxes), (x, y)
    # and the boxes keep the robot radius from every node and segment
    pts = [(d["x"], d["y"]) for _, d in G.nodes(data=True)] + [p for _, _, d in G.edges(data=True) for p in d["pts"]]
    for b in boxes:
        assert all(box_distance(b, x, y) >= 0.105 for x, y in pts), b


def inside(b, x, y):
    return box_distance(b, x, y) == 0.0


def box_distance(b, x, y):
    bx, by, L, T, yaw = b
    sx, sy = (L, T) if abs(math.sin(yaw)) < 0.5 else (T, L)
    return math.hypot(max(abs(x - bx) - sx / 2, 0.0), max(abs(y - by) - sy / 2, 0.0))


def test_room_with_two_doors_is_a_loop(tmp_path, capsys):
    img = canvas(14, 10)
    rect(img, 1, 1, 13, 2.4)  # corridor along the south
    rect(img, 3, 4, 11, 9)  # the room
    rect(img, 3.6, 2.4, 4.6, 4)  # west door, 1 m
    rect(img, 9.4, 2.4, 10.4, 4)  # east door
    walls_around_free(img)
    res, G = extract_with_places(tmp_path, img, [("Lobby", 1.8, 1.7), ("Room", 7, 7.5), ("End", 12.2, 1.7)], "Lobby",
                                 capsys)
    assert res["cycles"] == 1
    cycle = nx.cycle_basis(G)[0]
    ys = [G.nodes[n]["y"] for n in cycle]
    assert min(ys) < 2.4 and max(ys) > 4.0  # through the corridor and the room, i.e. both doors


def spokes(img, seed=1, n=60):
    """Thin rays of free space (1-2 cells wide, up to 3 m) from the free space into the unknown."""
    rng = np.random.RandomState(seed)
    H, W = img.shape
    free = np.argwhere(img == FREE)
    for _ in range(n):
        r, c = free[rng.randint(len(free))]
        a = rng.uniform(0, 2 * math.pi)
        for t in range(int(rng.uniform(0.5, 3.0) / RES)):
            rr, cc = int(r + t * math.sin(a)), int(c + t * math.cos(a))
            if not (0 <= rr < H and 0 <= cc < W):
                break
            if img[rr, cc] != FREE:
                img[rr, cc] = FREE
                if rng.rand() < 0.5 and cc + 1 < W:
                    img[rr, cc + 1] = FREE
    return img


def test_spokes_make_no_spurs(tmp_path, capsys):
    img = canvas(14, 9)
    rect(img, 1, 6, 13, 7.4)
    rect(img, 6.3, 1, 7.7, 7.4)
    spokes(img)
    res, G = extract_with_places(tmp_path, img, T_PLACES, "South", capsys)
    assert sorted(n for n, d in G.degree() if d == 1) == ["East", "South", "West"]
    assert res["cycles"] == 0
    # every node stays in the T's corridors, none out on a spoke
    for _, d in G.nodes(data=True):
        assert (1 <= d["x"] <= 13 and 6 <= d["y"] <= 7.4) or (6.3 <= d["x"] <= 7.7 and 1 <= d["y"] <= 7.4), d


def test_speckle_makes_no_loops(tmp_path, capsys):
    img = canvas(12, 10)
    rect(img, 1, 1, 11, 9)
    rng = np.random.RandomState(3)
    inner = np.argwhere(img == FREE)
    for r, c in inner[rng.choice(len(inner), 40, replace=False)]:
        img[r, c] = OCC if rng.rand() < 0.5 else UNK
    walls_around_free(img)
    code, res, err = tool([write_grid(tmp_path, img), "--out", tmp_path / "m.yaml", "--destinations", "2"], capsys)
    assert code == 0, err
    check_map(tmp_path, img)
    # the only loops are the straight shortcuts across the open room, none goes round a speck
    assert res["cycles"] <= res["shortcuts"]
    assert res["nodes"] <= 12


def test_two_parts_keep_homes(tmp_path, capsys):
    img = canvas(16, 6)
    rect(img, 1, 1, 5, 5)  # small room (Home's)
    rect(img, 7, 1, 15, 5)  # big room, not connected
    walls_around_free(img)
    grid = write_grid(tmp_path, img)
    res, G = extract_with_places(tmp_path, img, [("A", 2, 2), ("B", 4, 4)], "A", capsys, grid=grid)
    assert all(d["x"] < 5 for _, d in G.nodes(data=True))
    # a place in the other part is refused, naming it and the nearest free point of Home's part
    places2 = write_places(tmp_path, [("A", 2, 2), ("Far", 11, 3)], "p2.yaml")
    code, _, err = tool([grid, "--out", tmp_path / "m2.yaml", "--places", places2, "--home", "A"], capsys)
    assert code == 2 and "'Far'" in err and "another free part" in err and "nearest free point" in err
    assert not (tmp_path / "m2.yaml").exists()
    # without places Home is in the largest part
    code, res, err = tool([grid, "--out", tmp_path / "m3.yaml", "--destinations", "1"], capsys)
    assert code == 0, err
    G = graph_of(str(tmp_path / "m3.yaml"))
    assert all(d["x"] > 7 for _, d in G.nodes(data=True))


# -- refusals ------------------------------------------------------------------------------------------------------

def refused(args, capsys, *words):
    code, _, err = tool(args, capsys)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2, err
    assert lines and all(w in lines[-1] for w in words), lines
    return lines[-1]


def nothing_written(tmp_path):
    return not any(os.path.exists(tmp_path / f) for f in ("m.yaml", "m_world.yaml", "m.png"))


def test_refusals_of_the_grid(tmp_path, capsys):
    img = t_grid()
    good = write_grid(tmp_path, img)
    out = ["--out", tmp_path / "m.yaml"]
    os.remove(tmp_path / "g.pgm")
    refused([good] + out, capsys, "g.yaml", "image", "cannot open")
    with open(tmp_path / "g.pgm", "w") as f:
        f.write("not an image\n")
    refused([good] + out, capsys, "g.yaml", "not a readable PGM or PNG")
    for res in (0, -0.05, float("nan"), float("inf"), "abc"):
        bad = write_grid(tmp_path, img, name="r", extra={"resolution": res})
        refused([bad] + out, capsys, "r.yaml", "resolution")
    bad = write_grid(tmp_path, np.full_like(img, OCC), name="occ")
    refused([bad] + out, capsys, "occ.yaml", "no free space")
    bad = write_grid(tmp_path, img, name="o", extra={"origin": [0, 0]})
    refused([bad] + out, capsys, "o.yaml", "origin")
    refused([tmp_path / "missing.yaml"] + out, capsys, "missing.yaml")
    assert nothing_written(tmp_path)
    # --out equal to an input
    refused([good, "--out", good], capsys, "g.yaml", "input")
    assert open(good).read().startswith("free_thresh")


def test_refusals_of_places(tmp_path, capsys):
    img = t_grid()
    grid = write_grid(tmp_path, img)
    out = ["--out", tmp_path / "m.yaml"]

    def places_text(text, name="p.yaml"):
        p = tmp_path / name
        p.write_text(text)
        return p

    cases = [
        ("places: {a: 1}\n", "list"),
        ("- {name: A, x: 1, y: 2}\n", "places"),
        ("places: []\n", "empty"),
        ("places: [{name: A, x: 1}]\n", "missing 'y'"),
        ("places: [{name: A, x: 1, y: .nan}]\n", "finite"),
        ("places: [{name: A, x: 1, y: 2, z: 0}]\n", "unknown key 'z'"),
        ("places: [{name: A, x: 7, y: 2}, {name: A, x: 7, y: 3}]\n", "named twice"),
        ("places: [{name: 'a b', x: 7, y: 2}]\n", "not a map node name"),
        ("places: [{name: U, x: 7, y: 2}]\n", "not a map node name"),
        ("places: [{name: '%s', x: 7, y: 2}]\n" % ("x" * 256), "not a map node name"),
        ("places: [{name: A, x: 7, y: 2\n", "not YAML"),
        ("places: [{name: A, x: 7, y: 2}, {name: B, x: 7.05, y: 2}]\n", "0.050 m apart"),
    ]
    for text, word in cases:
        refused([grid, "--places", places_text(text)] + out, capsys, "p.yaml", word)
    # a place in a wall / unknown names the place and the nearest free point
    p = places_text("places: [{name: Home, x: 7.0, y: 1.8}, {name: Wall, x: 6.3, y: 4.0}]\n")
    line = refused([grid, "--places", p] + out, capsys, "p.yaml", "'Wall'", "nearest free point")
    assert "wall" in line
    p = places_text("places: [{name: Home, x: 7.0, y: 1.8}, {name: Void, x: 3.0, y: 3.0}]\n")
    refused([grid, "--places", p] + out, capsys, "p.yaml", "'Void'", "unknown space", "nearest free point")
    p = places_text("places: [{name: A, x: 7.0, y: 1.8}]\n")
    refused([grid, "--places", p, "--home", "B"] + out, capsys, "--home B")
    refused([grid, "--places", p, "--out", p], capsys, "p.yaml", "input")
    assert nothing_written(tmp_path)


def test_png_grid_with_negate_and_scale(tmp_path, capsys):
    """PNG image, negate: 1 (black free) read as map_server does: the same graph as the PGM."""
    img = t_grid()
    neg = (255 - img.astype(int)).astype(np.uint8)
    grid = write_grid(tmp_path, neg, name="n", ext="png", extra={"negate": 1, "mode": "scale"})
    res, G = extract_with_places(tmp_path, img, T_PLACES, "South", capsys, grid=grid)
    assert len([n for n, d in G.degree() if d >= 3]) == 1 and res["cycles"] == 0


def test_occupancy_grid_message_reads_as_map_saver_writes_it(tmp_path, capsys):
    """--topic's conversion (grid_topomap_ros.grid_from_message) on a message-shaped object: rows bottom-up,
    map_saver's thresholds (0-25 free, >= 65 occupied, else unknown), origin and yaw from the pose."""
    from types import SimpleNamespace as NS
    from lifelong_nav.grid_topomap_ros import grid_from_message
    from lifelong_nav.grid_topomap import GridError
    img = t_grid()
    v = np.where(img == FREE, 0, np.where(img == OCC, 100, -1)).astype(int)
    v[5, 5] = 30  # between the thresholds: unknown
    v[6, 6] = 25  # free
    info = NS(width=img.shape[1], height=img.shape[0], resolution=RES,
              origin=NS(position=NS(x=1.0, y=-2.0, z=0.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0)))
    g = grid_from_message(NS(info=info, data=v[::-1].ravel().tolist()), "/map")
    assert (g.free == ((img == FREE) | (np.arange(img.size).reshape(img.shape) == 6 * img.shape[1] + 6))).all()
    assert g.unknown[5, 5] and (g.occupied == (img == OCC)).all()
    assert g.to_xy(img.shape[0] - 1, 0) == pytest.approx((1.0 + RES / 2, -2.0 + RES / 2))
    with pytest.raises(GridError, match="/map: 3 cells of data"):
        grid_from_message(NS(info=info, data=[0, 0, 0]), "/map")
    code, _, err = tool([tmp_path / "g.yaml", "--topic", "/map", "--out", tmp_path / "m.yaml"], capsys)
    assert code == 2 and "either GRID.yaml or --topic" in err


def test_a_pillar_keeps_its_loop(tmp_path, capsys):
    img = canvas(10, 7)
    rect(img, 1, 1, 9, 6)
    rect(img, 4.7, 3.2, 5.3, 3.8, OCC)  # a 0.6 m pillar in the middle of the hall
    walls_around_free(img)
    res, G = extract_with_places(tmp_path, img, [("West", 1.8, 3.5), ("East", 8.2, 3.5)], "West", capsys)
    # a loop goes round the pillar: its polygon (nodes and via corners) holds the pillar's centre
    around = [c for c in nx.cycle_basis(G) if encloses(cycle_polygon(G, c), 5.0, 3.5)]
    assert around, nx.cycle_basis(G)


def cycle_polygon(G, cycle):
    """The closed polyline of a cycle of graph_of's graph: every edge's points, oriented along the cycle."""
    poly = []
    for a, b in zip(cycle, cycle[1:] + cycle[:1]):
        pts = G.edges[a, b]["pts"]
        if pts[0] != (G.nodes[a]["x"], G.nodes[a]["y"]):
            pts = pts[::-1]
        poly += pts[:-1]
    return poly


def encloses(poly, x, y):
    """Whether the point is inside the closed polygon (ray casting)."""
    inside = False
    for (x0, y0), (x1, y1) in zip(poly, poly[1:] + poly[:1]):
        if (y0 > y) != (y1 > y) and x < x0 + (y - y0) * (x1 - x0) / (y1 - y0):
            inside = not inside
    return inside


def test_braided_maze_grid_keeps_its_loops(tmp_path, capsys):
    """bench/gen_maze.py --braid --grid-out -> grid_to_topomap: the free space's holes (wall pieces not joined to
    the outer wall) are its loops; every hole with a wall at least 3 m long is one of the graph's (a loop round it
    is longer than the 6 m below which loops are cut), and there are no more loops than holes."""
    import subprocess
    from scipy import ndimage
    gen = os.path.join(REPO, "bench", "gen_maze.py")
    proc = subprocess.run([sys.executable, gen, "--corridor", "8", "--seed", "4", "--size", "64", "--braid", "0.15",
                           "--out", str(tmp_path / "b.map"), "--grid-out", str(tmp_path / "b.yaml")],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    img = np.array(Image.open(tmp_path / "b.pgm"))
    lab, n = ndimage.label(np.pad(img != FREE, 1, constant_values=True), structure=np.ones((3, 3)))
    outer = lab[0, 0]
    holes = [k for k in range(1, n + 1) if k != outer]
    big = 0
    for sl, k in zip(ndimage.find_objects(lab), range(1, n + 1)):
        if k != outer and max(sl[0].stop - sl[0].start, sl[1].stop - sl[1].start) * RES >= 3.0:
            big += 1
    assert big >= 1
    code, res, err = tool([tmp_path / "b.yaml", "--out", tmp_path / "m.yaml", "--destinations", "4"], capsys)
    assert code == 0, err
    check_map(tmp_path, img)
    assert big <= res["cycles"] - res["shortcuts"] <= len(holes)


# -- tightening (tighten.py) ---------------------------------------------------------------------------------------

def test_an_l_corridor_route_cuts_the_inner_corner(tmp_path, capsys):
    """A 2.4 m wide L corridor: the centre line turns at the middle of the corner (6 + 5.4 m); the route hugs the
    inner corner instead, at the clearance kept, like the free-space geodesic (about 9.3 m)."""
    img = canvas(12, 10)
    rect(img, 1, 6, 9, 8.4)
    rect(img, 6.6, 1, 9, 8.4)
    walls_around_free(img)
    res, G = extract_with_places(tmp_path, img, [("West", 1.8, 7.2), ("South", 7.8, 1.8)], "West", capsys)
    route = nx.dijkstra_path_length(G, "West", "South", weight="length")
    assert route < 11.4 - 1.5
    # the shortest way keeping 0.18 m from the inner corner (6.6, 6): tangents to that circle and the arc between
    c, rad = (6.6, 6.0), 0.18
    taut = 0.0
    angles = []
    for end in ((1.8, 7.2), (7.8, 1.8)):
        dist = math.dist(end, c)
        taut += math.sqrt(dist ** 2 - rad ** 2)
        angles.append(math.acos(rad / dist))
    between = abs(math.atan2(1.2, -4.8) - math.atan2(-4.2, 1.2))  # 240 degrees: round the side away from the walls
    taut += rad * (between - sum(angles))
    assert taut - 0.01 <= route < taut + 0.05, (route, taut)
    assert clearance_violations(G, img, 0.175) == []  # the clearance kept (0.185 m), less the field's sampling
    assert res["min_clearance_m"] >= 0.175


def test_tighten_moves_a_junction_and_a_corner(tmp_path):
    """tighten() on a hand-made graph in a room with a wall piece: the free junction moves toward the middle of its
    three fixed ends until the wall piece stops it, the corner of an edge over the wall piece slides down to the
    wall's end, the fixed nodes stay, the total shrinks and every segment keeps the clearance (brute force)."""
    import networkx as nx_
    from lifelong_nav.grid_topomap import Field, grid_from_values
    from lifelong_nav.grid_topomap.tighten import tighten
    p = np.ones((160, 160))
    p[20:140, 20:140] = 0.0  # a 6 x 6 m room (0.05 m cells), walls round it
    p[70:140, 78:82] = 1.0  # a wall piece from the room's south wall up to row 70
    field = Field(grid_from_values(p, 0.05))
    R = 0.185
    G = nx_.MultiGraph()
    fixed = {1: (40.0, 40.0), 2: (40.0, 120.0), 3: (120.0, 40.0), 5: (130.0, 50.0), 6: (130.0, 110.0)}
    for n, rc in list(fixed.items()) + [(4, (50.0, 110.0))]:
        G.add_node(n, rc=rc, F=float(field.at([rc])[0]))
    polys = [(1, 4, [(40.0, 40.0), (50.0, 110.0)]), (2, 4, [(40.0, 120.0), (50.0, 110.0)]),
             (3, 4, [(120.0, 40.0), (55.0, 80.0), (50.0, 110.0)]), (5, 6, [(130.0, 50.0), (45.0, 80.0), (130.0, 110.0)])]
    for u, v, pl in polys:
        assert all(field.visible(a, b, R) for a, b in zip(pl[:-1], pl[1:]))
        G.add_edge(u, v, poly=pl, src=u, length=0.0, path=pl)
    before = sum(sum(math.dist(a, b) for a, b in zip(pl[:-1], pl[1:])) for _, _, pl in polys)
    saved = tighten(G, field, R, 0.105, fixed=list(fixed))
    after = sum(sum(math.dist(a, b) for a, b in zip(d["poly"][:-1], d["poly"][1:])) for _, _, d in G.edges(data=True))
    assert saved > 40 and after == pytest.approx(before - saved)
    assert all(G.nodes[n]["rc"] == rc for n, rc in fixed.items())
    j = G.nodes[4]["rc"]  # from (50, 110) toward the middle of the three ends, stopped by the wall piece's end
    assert j[1] < 85 and G.nodes[4]["F"] >= R
    d = G.edges[5, 6, 0]
    corners = (d["poly"] if d["src"] == 5 else d["poly"][::-1])[1:-1]
    # from row 45 down to where both segments touch the wall piece's top corners (rows 69.5, 3.7 px round them)
    assert len(corners) == 1 and 50 < corners[0][0] < 66 and abs(corners[0][1] - 80) < 3, corners
    blocked = np.argwhere(p > 0.5)
    for u, v, d in G.edges(data=True):
        pl = d["poly"] if d["src"] == u else d["poly"][::-1]
        assert pl[0] == G.nodes[u]["rc"] and pl[-1] == G.nodes[v]["rc"]
        assert d["length"] == pytest.approx(sum(math.dist(a, b) for a, b in zip(pl[:-1], pl[1:])) * 0.05)
        for a, b in zip(pl[:-1], pl[1:]):  # every 0.1 pixel to every blocked cell's square
            for t in np.linspace(0, 1, int(math.dist(a, b) * 10) + 2):
                r, c = a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])
                dr = np.maximum(np.abs(blocked[:, 0] - r) - 0.5, 0)
                dc = np.maximum(np.abs(blocked[:, 1] - c) - 0.5, 0)
                assert np.hypot(dr, dc).min() * 0.05 >= R - 0.01, (u, v, r, c)


def test_tighten_keeps_a_junction_off_its_neighbours():
    """A junction whose geometric median lies on a neighbour (three ends, one of them close): Weiszfeld pulls it onto
    that neighbour, which made edges of 4 mm on willow. With min_edge the junction stops that far from it, and
    without it (the step unconstrained) it does reach the neighbour, so the check can fail."""
    import networkx as nx_
    from lifelong_nav.grid_topomap import Field, grid_from_values
    from lifelong_nav.grid_topomap.tighten import tighten
    p = np.ones((160, 160))
    p[20:140, 20:140] = 0.0  # an empty 6 x 6 m room (0.05 m cells)
    field = Field(grid_from_values(p, 0.05))

    def shortest_edge(min_edge):
        G = nx_.MultiGraph()
        # the angle at end 3 between ends 1 and 2 is over 120 degrees: the geometric median of the three is end 3
        ends = {1: (40.0, 40.0), 2: (40.0, 120.0), 3: (60.0, 80.0)}
        for n, rc in list(ends.items()) + [(4, (90.0, 80.0))]:
            G.add_node(n, rc=rc, F=float(field.at([rc])[0]))
        for n, rc in ends.items():
            G.add_edge(n, 4, poly=[rc, (90.0, 80.0)], src=n, length=0.0, path=[rc, (90.0, 80.0)])
        tighten(G, field, 0.185, 0.105, fixed=list(ends), passes=30, min_edge=min_edge)
        return min(math.dist(*(d["poly"][i] for i in (0, -1))) for _, _, d in G.edges(data=True))

    assert shortest_edge(0.0) < 2.0  # pixels: onto a neighbour
    assert shortest_edge(12.0) >= 12.0 - 1e-6  # 0.6 m, the contraction length (MERGE)
