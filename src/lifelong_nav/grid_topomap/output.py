"""grid_to_topomap's outputs as bytes and text (docs/grid_topomap.md): the graph map YAML (docs/map_format.md), the
world YAML (docs/world_format.md), the picture of the graph over the grid and the JSON summary line.
"""

import io
import json

import numpy as np


def _fmt(v, digits=3):
    s = ("%.*f" % (digits, v)).rstrip("0")
    s = s + "0" if s.endswith(".") else s
    return "0.0" if s in ("-0.0", "-0") else s


def map_text(name, result, world_name, header=""):
    """The graph map YAML (docs/map_format.md, graph maps): one flow mapping per node and per link."""
    lines = [("# " + h).rstrip() for h in header.strip("\n").splitlines()]
    lines += ["name: %s" % name, "frame_id: map", "world: %s" % world_name, "nodes:"]
    for n in result.nodes:
        lines.append("  - {name: %s, kind: %s, x: %s, y: %s}" % (n["name"], n["kind"], _fmt(n["x"]), _fmt(n["y"])))
    lines.append("links:" if result.links else "links: []")
    for e in result.links:
        s = "  - {from: %s, to: %s" % (e["from"], e["to"])
        if e["via"]:
            s += ", via: [%s]" % ", ".join("[%s, %s]" % (_fmt(x), _fmt(y)) for x, y in e["via"])
        lines.append(s + "}")
    return "\n".join(lines) + "\n"


def world_text(result, header=""):
    """The world YAML (docs/world_format.md): walls and the spawn pose at Home."""
    lines = [("# " + h).rstrip() for h in header.strip("\n").splitlines()]
    x, y, yaw = result.robot
    lines += ["frame_id: map", "robot: {x: %s, y: %s, yaw: %s}" % (_fmt(x, 4), _fmt(y, 4), _fmt(yaw, 4))]
    lines.append("walls:" if result.walls else "walls: []")
    for wx, wy, L, T, yaw in result.walls:
        lines.append("  - {x: %s, y: %s, length: %s, thickness: %s, yaw: %s}"
                     % (_fmt(wx, 4), _fmt(wy, 4), _fmt(L, 4), _fmt(T, 4), _fmt(yaw, 4)))
    lines.append("obstacles: []")
    return "\n".join(lines) + "\n"


def picture(grid, result, keep=None):
    """PNG bytes: the grid (free white, unknown grey, occupied black, the kept free part tinted), the graph's
    edges (blue, through their via corners), nodes (Home yellow, destinations red, waypoints blue) with names."""
    from PIL import Image, ImageDraw
    H, W = grid.H, grid.W
    scale = max(1, min(3, 2400 // max(H, W)))
    rgb = np.full((H, W, 3), 190, dtype=np.uint8)
    rgb[grid.free] = (255, 255, 255)
    if keep is not None:
        rgb[keep] = (225, 240, 225)
    rgb[grid.occupied] = (0, 0, 0)
    im = Image.fromarray(rgb).resize((W * scale, H * scale), Image.NEAREST)
    dr = ImageDraw.Draw(im)

    def P(rc):
        return ((rc[1] + 0.5) * scale, (rc[0] + 0.5) * scale)

    for poly in result.pixel_links:
        dr.line([P(p) for p in poly], fill=(30, 80, 220), width=max(1, scale))
    colours = {"home": (240, 190, 0), "destination": (220, 30, 30), "waypoint": (30, 80, 220)}
    for n, rc in zip(result.nodes, result.pixel_nodes):
        x, y = P(rc)
        rad = 2 + scale * (2 if n["kind"] != "waypoint" else 1)
        dr.ellipse([x - rad, y - rad, x + rad, y + rad], fill=colours[n["kind"]], outline=(0, 0, 0))
    font = None
    try:  # DejaVu when the system has it (matplotlib's dependency fonts-dejavu-core), else PIL's bitmap font
        from PIL import ImageFont
        font = ImageFont.truetype("DejaVuSans-Bold.ttf", 9 + 4 * scale)
    except (OSError, ImportError):
        font = None
    for n, rc in zip(result.nodes, result.pixel_nodes):
        if n["kind"] != "waypoint":
            x, y = P(rc)
            dr.text((x + 4 + 2 * scale, y - 6 - 2 * scale), n["name"], font=font, stroke_width=2,
                    stroke_fill=(255, 255, 255), fill=(150, 0, 0) if n["kind"] == "destination" else (110, 70, 0))
    buf = io.BytesIO()
    im.save(buf, format="PNG")
    return buf.getvalue()


def summary_json(result, out, world, wall_s):
    d = dict(result.stats)
    d.update({"places": result.places, "world": world, "out": out, "wall_s": round(wall_s, 3)})
    return json.dumps(d)
