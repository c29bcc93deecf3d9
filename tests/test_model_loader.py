"""Systems declared in a file (docs/real_data.md sections 4-5): tl.load_model."""

from __future__ import annotations

import pytest

import transcend_lab as tl
from transcend_lab.model.bondgraph import BondGraph
from transcend_lab.model.loader import load_model
from transcend_lab.systems import model_names, model_path


def three_tank_in_python() -> BondGraph:
    """The three-tank system built with the Python API, element by element."""
    bg = BondGraph()
    bg.add_element("Sf", "Qpump", param="Qpump")
    for i in (1, 2, 3):
        bg.add_junction("0", f"0_t{i}", label=f"p{i}")
        bg.add_element("C", f"C{i}", param=f"C{i}")
    for a, b in ((1, 2), (2, 3)):
        bg.add_junction("1", f"1_{a}{b}", label=f"q{a}{b}")
        bg.add_element("R", f"R{a}{b}", param=f"R{a}{b}")
    bg.add_element("R", "R3", param="R3")
    for tail, head in (("Qpump", "0_t1"), ("0_t1", "C1"), ("0_t1", "1_12"), ("1_12", "R12"),
                       ("1_12", "0_t2"), ("0_t2", "C2"), ("0_t2", "1_23"), ("1_23", "R23"),
                       ("1_23", "0_t3"), ("0_t3", "C3"), ("0_t3", "R3")):
        bg.add_bond(tail, head)
    for i in (1, 2, 3):
        bg.add_sensor(f"h{i}", f"p{i}")
    return bg


def test_three_tank_file_equals_the_python_built_tcg():
    m = tl.load_model(model_path("three_tank"))
    ref = three_tank_in_python().to_tcg()
    assert sorted(map(tuple, m.tcg.edge_list())) == sorted(map(tuple, ref.edge_list()))
    assert m.tcg.measurements == ref.measurements
    assert sorted(map(str, m.tcg.faults())) == sorted(map(str, ref.faults()))
    assert m.units == {"h1": "m", "h2": "m", "h3": "m"} and m.name == "three_tank"


def test_diagnosability_of_the_shipped_models():
    three = tl.diagnosability(tl.load_model(model_path("three_tank")).tcg)
    assert sorted(sorted(map(str, g)) for g in three.groups) == [["Qpump+", "R3+"],
                                                                 ["Qpump-", "R3-"]]
    skab = tl.diagnosability(tl.load_model(model_path("skab")).tcg)
    groups = sorted(sorted(map(str, g)) for g in skab.groups)
    assert groups == [["Hpump+", "Rvalve_in-"], ["Hpump-", "Rvalve_in+"]]
    # the two valves close with opposite pressure signatures: separable
    assert skab.matrix.loc["Rvalve_in+", "Pressure"][0] == "-"
    assert skab.matrix.loc["Rvalve_out+", "Pressure"][0] == "+"
    assert not skab.undetectable and not three.undetectable


def test_shipped_names():
    assert model_names() == ["cooling", "cooling_all", "skab", "three_tank"]
    with pytest.raises(ValueError, match="unknown model 'boiler'"):
        model_path("boiler")
    # tl.load_model takes a shipped name as --model does
    assert tl.load_model("skab").path == model_path("skab")
    with pytest.raises(ValueError, match="unknown model 'boiler'"):
        tl.load_model("boiler")
    with pytest.raises(ValueError, match=r"tl\.cooling_model\(\)"):
        tl.load_model("cooling")


def _write(tmp_path, text):
    p = tmp_path / "m.toml"
    p.write_text(text)
    return p


TANK = '''
junctions = [{kind = "0", name = "0_t", label = "p"}]
elements = [{kind = "Sf", name = "q_in"}, {kind = "C", name = "C", param = "C"},
            {kind = "R", name = "R", param = "R"}]
bonds = [["q_in", "0_t"], ["0_t", "C"], ["0_t", "R"]]
sensors = [{name = "level", variable = "p", unit = "m", resolution = 0.01}]
[system]
name = "tank"
[monitor]
glr_window_s = 30.0
'''


def test_a_small_file_and_its_settings(tmp_path):
    m = load_model(_write(tmp_path, TANK))
    assert m.resolution == {"level": 0.01} and m.monitor == {"glr_window_s": 30.0}
    assert m.columns == {"level": "level"} and m.path.name == "m.toml"


@pytest.mark.parametrize("edit, message", [
    (lambda t: t.replace('["0_t", "R"]', '["0_t", "Rx"]'), "unknown element 'Rx'"),
    (lambda t: t.replace('variable = "p"', 'variable = "h"'), "sensor 'level': unknown variable"),
    (lambda t: t.replace('kind = "C"', 'kind = "Q"'), "elements\\[1\\].*kind"),
    (lambda t: "faults = ['Z']\n" + t, "faults: \\['Z'\\] are not the param"),
    (lambda t: "colour = 1\n" + t, "unknown key"),
    (lambda t: t.replace('name = "tank"', ''), "\\[system\\]: 'name'"),
    (lambda t: t.replace("sensors = [", "sensors = [{name = 'x', variable = 'p', gain = 2}, "),
     "sensors\\[0\\]: unknown key"),
    (lambda t: t + "[[", "not valid TOML"),
    (lambda t: t.replace('["0_t", "C"], ', ''), "needs 1 bond"),
    # a typo inside an entry would otherwise drop a candidate or a label without a word
    (lambda t: t.replace('param = "R"}', 'parm = "R"}'), "elements\\[2\\]: unknown key.*'parm'"),
    (lambda t: t.replace('label = "p"', 'lable = "p"'), "junctions\\[0\\]: unknown key.*'lable'"),
    (lambda t: t.replace('name = "tank"', 'name = "tank"\nauthor = "x"'),
     "\\[system\\]: unknown key.*'author'"),
    (lambda t: t.replace('unit = "m"', 'unit = "furlong"'), "sensors\\[0\\]: unknown unit"),
    (lambda t: "faults = []\n" + t, "faults: expected at least one"),
    (lambda t: t + "[recording]\nsepp = ';'\n", "\\[recording\\]: unknown key.*'sepp'"),
    (lambda t: t + "[recording]\nsep = ';;'\n", "'sep' expected one character"),
    (lambda t: t + "[recording]\nnominal_rows = -5\n", "'nominal_rows' expected an integer"),
])
def test_bad_files_name_the_file_and_the_key(tmp_path, edit, message):
    path = _write(tmp_path, edit(TANK))
    with pytest.raises(ValueError, match=message) as err:
        load_model(path)
    assert str(path) in str(err.value)


def test_missing_file():
    with pytest.raises(FileNotFoundError, match="no such model file"):
        load_model("nowhere.toml")


def test_a_folder_is_not_a_model_file(tmp_path):
    (tmp_path / "d.toml").mkdir()
    with pytest.raises(ValueError, match="is a folder"):
        load_model(tmp_path / "d.toml")


@pytest.mark.parametrize("line, message", [
    ("glr_windw_s = 30.0", "unknown field 'glr_windw_s'; did you mean 'glr_window_s'"),
    ("false_alarm_interval = 0", "false_alarm_interval"),
    ("glr_window_s = 0", "glr_window_s: expected a finite number of seconds > 0"),
])
def test_the_api_loader_checks_the_monitor_table_when_reading(tmp_path, line, message):
    path = _write(tmp_path, TANK.replace("glr_window_s = 30.0", line))
    load_model(path)                      # the model layer knows no monitor
    with pytest.raises(ValueError, match=message) as err:
        tl.load_model(path)
    assert str(err.value).startswith(f"{path}: [monitor]")


def test_fault_set_restricts_candidates(tmp_path):
    m = load_model(_write(tmp_path, "faults = ['R']\n" + TANK))
    assert sorted(map(str, m.tcg.faults())) == ["R+", "R-"]
