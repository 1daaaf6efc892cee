"""The command line: exit codes and one-line errors that name the key (issue 2, docs/architecture.md 5)."""

import json
import subprocess
import sys
import textwrap

import pytest

from cosim.cli import main

SOFT1 = "trimaran_soft1"


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_check_shipped_case_by_name(capsys):
    code, out, err = run_cli(capsys, "check", SOFT1)
    assert code == 0, err
    assert "modal" in out and "7 DOFs" in out  # heave + 3 modes of each of the arches A and B
    assert "508.4265" in out  # Table 1, Soft 1, omega_1


def test_check_names_the_reference_and_what_the_summary_reports(capsys):
    """`cosim check` says what a case with a [reference] is compared against and which
    summary.json keys that writes; a case without one says nothing of it."""
    from cosim.validation.metrics import REFERENCE_TEXT

    code, out, err = run_cli(capsys, "check", "dam_break")
    assert code == 0, err
    line = [ln for ln in out.splitlines() if ln.startswith("  reference")]
    assert line == [f"  reference    dam_break: {REFERENCE_TEXT['dam_break']}"]
    assert "front_rms_koshizuka_oka_mps" in line[0] and "Martin & Moyce" in line[0]
    code, out, _ = run_cli(capsys, "check", "trimaran_rigid")
    assert code == 0 and "reference" not in out
    import dataclasses

    from cosim.config import ReferenceSection

    kind = next(f for f in dataclasses.fields(ReferenceSection) if f.name == "kind")
    assert set(REFERENCE_TEXT) == set(kind.metadata["choices"])   # every kind is described


def test_check_json_rigid_builds_no_arch(capsys):
    code, out, _ = run_cli(capsys, "check", "trimaran_rigid", "--json")
    scene = json.loads(out)
    assert code == 0
    assert scene["structure"]["dofs"] == 1
    assert "arch" not in scene["structure"]
    # the rigid arches' load and water gap are measured (Table 2 has a rigid column), nothing
    # else of an arch
    assert [o for o in scene["outputs"] if o.startswith("arch/")] == ["arch/force", "arch/clearance"]


def test_modes_json_contract(capsys):
    code, out, _ = run_cli(capsys, "modes", SOFT1, "--json")
    assert code == 0
    result = json.loads(out)
    assert set(result) == {"case", "panels"} and result["case"] == SOFT1
    assert [p["name"] for p in result["panels"]] == ["A", "B"]
    for panel in result["panels"]:
        assert set(panel) == {"name", "span", "modal", "fe"}
        assert panel["span"] == pytest.approx(0.121224, rel=1e-12)
        # Table 1 of the paper (tests/data/trimaran_paper.toml), Soft 1
        assert panel["modal"] == pytest.approx([508.4265, 1401.4972, 2747.4948], rel=1e-6)
        assert panel["fe"] == pytest.approx(panel["modal"], rel=1e-4)  # 40 elements


def test_set_override_changes_the_case(capsys):
    # Stiff = Soft 1 with twice the thickness: omega scales with t (EI/rho_l ~ t^2)
    code, out, _ = run_cli(capsys, "modes", SOFT1, "--json", "--set", "structure.arch.thickness=1.4e-3",
                           "--set", "structure.n_modes=4")
    (a, b) = json.loads(out)["panels"]
    assert code == 0 and len(a["modal"]) == len(b["modal"]) == 4
    assert a["modal"][:3] == pytest.approx([1016.8530, 2802.9943, 5494.9896], rel=1e-6)
    assert b["modal"] == a["modal"]


def test_modes_of_a_case_without_arches_exits_2(capsys):
    code, out, err = run_cli(capsys, "modes", "trimaran_rigid", "--json")
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "structure.arch" in err


def write_case(tmp_path, body):
    path = tmp_path / "case.toml"
    path.write_text(textwrap.dedent(body))
    return str(path)


BASE = """
[case]
name = "beam"
end_time = 0.1
[structure]
model = "modal"
mass = 15.067
n_modes = 3
[structure.arch]
youngs_modulus = 3.25e9
density = 1190.0
thickness = 0.7e-3
span = 0.121224
"""

BAD_CASES = {
    "unknown key": (BASE.replace("n_modes = 3", "n_modes = 3\nmodes = 3"), "structure.modes"),
    "wrong type": (BASE.replace("n_modes = 3", 'n_modes = "three"'), "structure.n_modes"),
    "negative thickness": (BASE.replace("thickness = 0.7e-3", "thickness = -0.7e-3"),
                           "structure.arch.thickness"),
    "zero span": (BASE.replace("span = 0.121224", "span = 0.0"), "structure.arch.span"),
    "n_modes < 1": (BASE.replace("n_modes = 3", "n_modes = 0"), "structure.n_modes"),
    "modal with no arch": (BASE.split("[structure.arch]")[0], "structure.arch"),
    "malformed TOML": (BASE.replace("[structure]", "[structure"), "line"),
    "unknown model": (BASE.replace('"modal"', '"modl"'), "structure.model"),
    "float for int": (BASE.replace("n_modes = 3", "n_modes = 3.5"), "structure.n_modes"),
    "missing required": (BASE.replace("end_time = 0.1", ""), "case.end_time"),
    "arch too heavy": (BASE.replace("mass = 15.067", "mass = 0.1"), "mass"),
}


@pytest.mark.parametrize("name", sorted(BAD_CASES))
@pytest.mark.parametrize("command", ["check", "modes"])
def test_bad_input_exits_2_with_one_line_naming_the_key(capsys, tmp_path, name, command):
    text, key = BAD_CASES[name]
    code, out, err = run_cli(capsys, command, write_case(tmp_path, text))
    assert code == 2, (name, out, err)
    assert err.count("\n") == 1, err
    assert key in err, err
    assert "Traceback" not in err


def test_bad_override_exits_2(capsys):
    code, _, err = run_cli(capsys, "check", SOFT1, "--set", "fluid.spacing=-1")
    assert code == 2 and "fluid.spacing" in err
    code, _, err = run_cli(capsys, "check", SOFT1, "--set", "nodots")
    assert code == 2 and "section.key=value" in err


def test_unknown_case_name_lists_shipped_cases(capsys):
    code, _, err = run_cli(capsys, "check", "no_such_case")
    assert code == 2 and "trimaran_soft1" in err


def test_console_script_no_traceback(tmp_path):
    """The installed `cosim` entry point, as a user runs it."""
    path = write_case(tmp_path, BAD_CASES["negative thickness"][0])
    proc = subprocess.run([sys.executable, "-m", "cosim.cli", "modes", path],
                          capture_output=True, text=True)
    assert proc.returncode == 2
    assert "structure.arch.thickness" in proc.stderr and "Traceback" not in proc.stderr


def test_unknown_key_suggests_the_near_one(capsys):
    code, _, err = run_cli(capsys, "check", SOFT1, "--set", "fluid.spaceing=0.02")
    assert code == 2 and err.count("\n") == 1
    assert "fluid.spaceing: unknown key; did you mean spacing?" in err
    code, _, err = run_cli(capsys, "check", SOFT1, "--set", "fluid.zzz=1")
    assert code == 2 and "did you mean" not in err and "allowed keys here" in err
