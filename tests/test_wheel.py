"""The package as a user installs it (issue 19): a wheel, installed outside the checkout.

Builds the wheel offline from a copy of the sources (`pip wheel --no-deps --no-build-isolation
--no-index`, the environment's setuptools and wheel: the dev extra), installs it with --no-deps
into a fresh virtual environment that sees this environment's dependencies, and from a folder
outside the checkout runs `cosim cases`, `cosim check` on every shipped case, a wrong case name,
and `cosim run dam_break --max-steps 3`, whose dam-break metric reads the Martin & Moyce data from
the installed package. About a minute on two cores, most of it numba compiling the installed copy.
"""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tomllib
import venv
import zipfile
from pathlib import Path

import pytest

from cosim.config import CASES_DIR, shipped_cases
from cosim.hull import shipped_sections

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PACKAGES = PYPROJECT["tool"]["setuptools"]["packages"]
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")


def _run(argv, cwd, env, timeout=300):
    proc = subprocess.run([str(a) for a in argv], cwd=cwd, env=env, capture_output=True,
                          text=True, timeout=timeout)
    return proc


def _checked(argv, cwd, env, timeout=300):
    proc = _run(argv, cwd, env, timeout)
    assert proc.returncode == 0, f"{argv}\n{proc.stdout}\n{proc.stderr}"
    return proc


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    """The wheel built from a copy of the sources (the checkout is not written to)."""
    work = tmp_path_factory.mktemp("build")
    src = work / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    for package in sorted({p.split(".")[0] for p in PACKAGES}):  # a subpackage comes along
        shutil.copytree(ROOT / package, src / package, ignore=IGNORE)
    env = {**os.environ, "PIP_DISABLE_PIP_VERSION_CHECK": "1", "PIP_NO_INPUT": "1"}
    proc = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                 "--no-index", "-w", work / "dist", src], work, env)
    assert proc.returncode == 0, ("building the wheel needs setuptools and wheel in this "
                                  "environment (pip install -e '.[dev]'):\n"
                                  f"{proc.stdout}\n{proc.stderr}")
    wheels = list((work / "dist").glob("cosim-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def installed(wheel, tmp_path_factory):
    """(python, cosim script, env for subprocesses, a user's folder outside the checkout)."""
    base = tmp_path_factory.mktemp("installed")
    prefix = base / "venv"
    venv.EnvBuilder(system_site_packages=True, with_pip=False).create(prefix)
    bindir = prefix / ("Scripts" if os.name == "nt" else "bin")
    python = bindir / ("python.exe" if os.name == "nt" else "python")
    site = Path(_checked([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                         base, os.environ).stdout.strip())
    if sys.prefix != sys.base_prefix:
        # this environment is itself a virtual environment: let the new one see its
        # dependencies (numpy, numba, ...). A .pth line adds the folder only: the editable
        # install of the checkout there (a .pth of its own) is not run, so cosim comes from the
        # wheel.
        outer = {sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]}
        (site / "outer_env.pth").write_text("".join(f"{p}\n" for p in sorted(outer)))
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env.update(PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1", OPENBLAS_NUM_THREADS="1")
    _checked([sys.executable, "-m", "pip", "--python", python, "install", "--no-deps",
              "--no-index", "--quiet", wheel], base, env)
    user = base / "user"
    user.mkdir()
    assert ROOT not in user.parents
    return python, bindir / "cosim", env, user


def test_every_subpackage_is_listed():
    # setuptools ships only the packages pyproject.toml lists: a subpackage left out of the list
    # would be missing from the wheel
    found = {".".join(p.parent.relative_to(ROOT).parts)
             for top in {q.split(".")[0] for q in PACKAGES}
             for p in (ROOT / top).rglob("__init__.py")}
    assert found == set(PACKAGES)


def test_the_wheel_carries_the_cases_hulls_and_reference_data(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for case in shipped_cases():
        assert f"cosim/cases/{case}.toml" in names, case
    for hull in shipped_sections():
        assert f"cosim/cases/hulls/{hull}.toml" in names, hull
    from cosim.validation.references import DAM_BREAK_FRONTS

    for file, _ in DAM_BREAK_FRONTS.values():
        assert f"cosim/validation/references_data/{file}" in names, file
    assert not any(n.startswith("tests/") for n in names)


def test_installed_package_runs_from_outside_the_checkout(installed):
    python, cosim, env, user = installed
    probe = _checked([python, "-c", (
        "import json, cosim, cosim.config as c, cosim.hull as h, cosim.validation.references as r\n"
        "T, Z = r.martin_moyce()\n"
        "print(json.dumps({'cosim': cosim.__file__, 'cases': str(c.CASES_DIR),"
        " 'hulls': str(h.HULLS_DIR), 'csv': str(r.MARTIN_MOYCE_CSV), 'rows': len(T),"
        " 'first': [float(T[0]), float(Z[0])]}))")], user, env)
    found = json.loads(probe.stdout)
    prefix = python.parent.parent
    for key in ("cosim", "cases", "hulls", "csv"):  # all from the installed copy
        assert Path(found[key]).is_relative_to(prefix), (key, found[key])
    assert found["rows"] == 10 and found["first"] == [0.849, 1.245]

    listing = _checked([cosim, "cases"], user, env).stdout
    assert f"case files in {found['cases']}" in listing  # the console script is the wheel's
    for name in shipped_cases():
        assert any(line.split()[0] == name for line in listing.splitlines()), name

    # cosim check on every shipped case (one process: numba and scipy import once)
    checks = _checked([python, "-c", (
        "import contextlib, io, sys\n"
        "from cosim.cli import main\n"
        "from cosim.config import shipped_cases\n"
        "bad = []\n"
        "for name in shipped_cases():\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        code = main(['check', name])\n"
        "    bad += [name] if code else []\n"
        "print(' '.join(shipped_cases())); print('bad', bad)")], user, env, timeout=600)
    listed, bad = checks.stdout.splitlines()[-2:]
    assert listed.split() == shipped_cases() and bad == "bad []", checks.stdout + checks.stderr

    wrong = _run([cosim, "run", "dam_brake", "--out", "r0"], user, env)
    assert wrong.returncode == 2 and "CASE" in wrong.stderr
    assert all(name in wrong.stderr for name in shipped_cases()), wrong.stderr

    _checked([cosim, "run", "dam_break", "--max-steps", "3", "--out", "r1", "--quiet"], user, env,
             timeout=600)
    summary = json.loads((user / "r1" / "summary.json").read_text())
    assert summary["case"] == "dam_break" and summary["steps"] == 3
    # the metric read the data (three steps are too short for the comparison, and it says so)
    assert "too short" in summary["note"] and "not found" not in summary["note"]
    assert CASES_DIR.is_relative_to(ROOT)  # the checkout's own copy was not the one used
