"""stack_client's arguments and files, checked before anything is sent or driven (src/lifelong_nav/stack_client_ros.py):
an output that cannot be written, or a --yaml map the manager would refuse for its size, ends with exit 2 and one
line, never a traceback or a drive first. No ROS master is needed: these are refused before rospy starts."""
import pytest

from lifelong_nav import stack_client_ros as sc


@pytest.mark.parametrize("flag", ["--out", "--odom-csv"])
def test_outputs_that_cannot_be_written_are_refused_before_the_drive(tmp_path, flag):
    for bad in ("/dev/full", str(tmp_path), str(tmp_path / "no" / "such.json")):
        with pytest.raises(sc.ClientError):
            sc.parse_args(["navigate", "D5", flag, bad])
    assert sc.parse_args(["navigate", "D5", flag, str(tmp_path / "ok.json")]).goal == "D5"


def test_main_reports_a_bad_output_in_one_line(tmp_path, capsys):
    assert sc.main(["navigate", "D5", "--out", "/dev/full"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "Traceback" not in err and "/dev/full" in err


def test_a_yaml_over_the_limit_or_not_utf8_is_refused_before_sending(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_bytes(b"#" * 2000)
    args = sc.parse_args(["update-map", "--yaml", str(big), "--max-yaml-bytes", "1000"])
    with pytest.raises(sc.ClientError, match="1000 bytes"):
        sc.update_map(args)
    bad = tmp_path / "bad.yaml"
    bad.write_bytes(b"name: caf\xe9\n")
    with pytest.raises(sc.ClientError, match="UTF-8"):
        sc.update_map(sc.parse_args(["update-map", "--yaml", str(bad)]))


def test_a_box_and_its_trigger_go_together_and_are_numbers():
    box = ["--box", "hall_box", "5.55", "0", "0.4", "1.6"]
    args = sc.parse_args(["navigate", "D3", "--box-when-next", "X1"] + box)
    assert args.box == ["hall_box", "5.55", "0", "0.4", "1.6"] and args.box_when_next == "X1"
    with pytest.raises(sc.ClientError, match="go together"):
        sc.parse_args(["navigate", "D3"] + box)
    with pytest.raises(sc.ClientError, match="go together"):
        sc.parse_args(["navigate", "D3", "--box-when-next", "X1"])
    for bad in (["b", "nan", "0", "1", "1"], ["b", "0", "0", "0", "1"], ["b", "x", "0", "1", "1"]):
        with pytest.raises(sc.ClientError, match="finite numbers"):
            sc.parse_args(["navigate", "D3", "--box-when-next", "X1", "--box"] + bad)


def test_reopen_takes_both_nodes_or_none():
    assert sc.parse_args(["reopen"]).from_node == ""
    assert sc.parse_args(["reopen", "X1", "X4"]).to_node == "X4"
    with pytest.raises(sc.ClientError, match="both nodes"):
        sc.parse_args(["reopen", "X1"])
