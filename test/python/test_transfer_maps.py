"""The changed hospitals of the transfer experiments (maps/hospital_blocked.yaml, maps/hospital_wing.yaml,
maps/lifelong/*.yaml): counts, beta0, drivable corridors in their worlds, branch labels that agree with the
geometry, and files that are exactly what the generator writes."""

import os
import sys

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.path.join(REPO, "src"))

from lifelong_nav import transfer_maps  # noqa: E402
from lifelong_nav import transfer_metrics as tm  # noqa: E402
from lifelong_nav.topomap import branch_mismatches, load_map  # noqa: E402
from lifelong_nav.world import load_world, polyline_clearance, segment_box_distance  # noqa: E402

MAPS = os.path.join(REPO, "maps")
MIN_CLEARANCE = 0.3  # m, as for the shipped maps
STEMS = sorted(transfer_maps.MAPS)
# stem -> (nodes, destinations)
COUNTS = {
    "hospital_blocked": (54, 28),
    "hospital_wing": (58, 32),
    "lifelong/hospital_1_blocked": (54, 28),
    "lifelong/hospital_2_wing": (60, 32),
    "lifelong/hospital_3_imaging_closed": (57, 30),
    "lifelong/hospital_4_reopened": (55, 30),
    "lifelong/hospital_5_vaccination": (56, 31),
}


def _path(stem):
    return os.path.join(MAPS, stem + ".yaml")


@pytest.mark.parametrize("stem", STEMS)
def test_counts(stem):
    m = load_map(_path(stem))
    assert (m.num_nodes, m.num_goals) == COUNTS[stem]


def test_beta0_of_the_two_hospital_changes():
    hospital = os.path.join(MAPS, "hospital.yaml")
    assert tm.beta0(hospital, _path("hospital_blocked")) == pytest.approx(53.0 / 55.0)
    assert tm.beta0(hospital, _path("hospital_wing")) == pytest.approx(53.0 / 59.0)


def test_lifelong_sequence_beta0():
    chain = [os.path.join(MAPS, "hospital.yaml")] + [_path(s) for s in transfer_maps.LIFELONG]
    b = [tm.beta0(a, c) for a, c in zip(chain, chain[1:])]
    assert b == pytest.approx([53 / 55.0, 55 / 61.0, 1.0, 1.0, 56 / 57.0])


@pytest.mark.parametrize("stem", STEMS)
def test_every_edge_is_drivable_and_every_node_is_in_free_space(stem):
    m = load_map(_path(stem))
    w = load_world(m.world)
    boxes = w.walls + w.obstacles
    bad = []
    for p, c in m.edges():
        d, box = polyline_clearance(m.edge_polyline(c), boxes)
        if d < MIN_CLEARANCE:
            bad.append((p, c, round(d, 3)))
    assert bad == []
    for n in m.nodes:
        assert min(segment_box_distance(n.pose, n.pose, b) for b in boxes) >= MIN_CLEARANCE, n.name


@pytest.mark.parametrize("stem", STEMS)
def test_branch_labels_agree_with_the_geometry(stem):
    assert branch_mismatches(load_map(_path(stem))) == []


def test_the_blocked_corridor_is_blocked_in_the_world():
    m = load_map(_path("hospital_blocked"))
    w = load_world(m.world)
    names = {n.name: n for n in m.nodes}
    a, b = names["V3"].pose, names["V4"].pose
    d = min(segment_box_distance(a, b, o) for o in w.obstacles)
    assert d == 0.0  # the straight V3-V4 corridor runs into the trolley park
    assert names["V4"].parent == "V19" and names["V19"].parent == "Y2"


def test_reopened_hospital_has_the_original_corridor_back():
    m = load_map(_path("lifelong/hospital_4_reopened"))
    names = {n.name: n for n in m.nodes}
    assert names["V4"].parent == "V3" and "Y1" not in names
    assert not [o for o in load_world(m.world).obstacles if o.name == "trolley_park"]


@pytest.mark.parametrize("stem", STEMS)
def test_files_are_what_the_generator_writes(stem):
    text, wname, wtext = transfer_maps.map_files(stem)
    with open(_path(stem)) as f:
        assert f.read() == text
    with open(os.path.join(os.path.dirname(_path(stem)), wname)) as f:
        assert f.read() == wtext
