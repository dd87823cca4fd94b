"""What ``import auv_control`` and ``auv-control --help`` import: no heavy module until used.

The top level reads the owner of each public name from the sources
(``_namespace.static_names``) and imports it on first use; these tests check
that table against the modules themselves, and, in fresh processes, which
modules each step loads (behaviour, not timing).
"""

import importlib
import json
import subprocess
import sys

import pytest

import auv_control
from auv_control._namespace import static_names

#: Imported by python-control (scipy, matplotlib) or by a compiled kernel (numba):
#: a second or more each, so never by ``import auv_control`` or a ``--help``.
HEAVY = ("control", "scipy", "matplotlib", "numba")


def _fresh(code):
    """Run `code` in a new interpreter; return what it printed as JSON."""
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          check=True)
    return json.loads(done.stdout)


def test_the_table_read_from_the_sources_is_the_subpackages_all():
    # Built the eager way: each subpackage imports its modules (_MODULES) and
    # joins their __all__; the top level must list the same names in the same order.
    subpackages = [importlib.import_module(f"auv_control.{name}")
                   for name in auv_control._SUBPACKAGES]
    assert auv_control.__all__ == [name for sub in subpackages for name in sub.__all__]
    for name, owner in static_names(auv_control.__path__[0], auv_control._SUBPACKAGES).items():
        module = importlib.import_module(f"auv_control.{owner}")
        assert name in module.__all__, (name, owner)
        assert getattr(auv_control, name) is getattr(module, name), name


def test_dir_lists_every_public_name_and_subpackage():
    listed = set(dir(auv_control))
    assert set(auv_control.__all__) <= listed
    assert set(auv_control._SUBPACKAGES) <= listed
    assert "__version__" in listed


def test_star_import_gives_every_public_name():
    namespace = {}
    exec("from auv_control import *", namespace)
    assert set(namespace) - {"__builtins__"} == set(auv_control.__all__)


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="module 'auv_control' has no attribute 'simulat'"):
        auv_control.simulat  # noqa: B018
    with pytest.raises(ImportError, match="cannot import name 'simulat'"):
        from auv_control import simulat  # noqa: F401


def test_static_names_reads_literals_over_lines_and_annotated(tmp_path):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "__init__.py").write_text(
        '"""Doc."""\n\nfrom x import y\n\n_MODULES = (\n    "a",  # first\n    "b",\n)\n'
        "__all__ = y(__name__, _MODULES)\n"
    )
    (tmp_path / "sub" / "a.py").write_text('__all__: list[str] = ["p", "q"]\n')
    (tmp_path / "sub" / "b.py").write_text('"""Doc."""\n\n__all__ = [\n    "r",\n]\n\nr = 1\n')
    assert static_names(str(tmp_path), ["sub"]) == {"p": "sub.a", "q": "sub.a", "r": "sub.b"}


@pytest.mark.parametrize("assignment", ["__all__ = names()", "__all__ = 'p'", "__all__ = [1]",
                                        "__all__ += ['p']", "ALL = ['p']"])
def test_static_names_rejects_what_it_cannot_read(tmp_path, assignment):
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "__init__.py").write_text('_MODULES = ("a",)\n')
    (tmp_path / "sub" / "a.py").write_text(assignment + "\n")
    with pytest.raises(ValueError, match=r"a\.py: __all__ must be assigned a literal list or "
                                         r"tuple of strings"):
        static_names(str(tmp_path), ["sub"])


def test_import_loads_no_heavy_module():
    # The version, __all__ and dir() are answered without importing a subpackage.
    loaded, subpackages, count = _fresh(
        "import json, sys\nimport auv_control\n"
        "assert auv_control.__version__\nnames = auv_control.__all__\ndir(auv_control)\n"
        f"print(json.dumps([sorted(m for m in {HEAVY!r} if m in sys.modules), "
        "sorted(m for m in sys.modules if m.count('.') == 1 and m.startswith('auv_control.')"
        " and not m.split('.')[1].startswith('_')), len(names)]))"
    )
    assert loaded == [] and subpackages == []
    assert count == len(auv_control.__all__)


def test_first_use_imports_the_owning_subpackage_only():
    # A subpackage used as an attribute is imported then; the parameters are in
    # vehicles/ (which imports blocks/ below it): nothing above is imported, and
    # each name is its module's own object.
    found = _fresh(
        "import json, sys\nimport auv_control\nvehicles = auv_control.vehicles\n"
        "p = auv_control.SteeringParameters\n"
        "print(json.dumps({"
        "'same': vehicles is sys.modules['auv_control.vehicles']"
        " and p is sys.modules['auv_control.vehicles.parameters'].SteeringParameters,"
        "'simulation': 'auv_control.simulation' in sys.modules,"
        "'studies': 'auv_control.studies' in sys.modules}))"
    )
    assert found == {"same": True, "simulation": False, "studies": False}


def test_from_import_imports_the_owning_module():
    from auv_control import simulate

    assert simulate is sys.modules["auv_control.simulation.response"].simulate


def test_help_of_the_command_line_and_of_each_command_loads_no_heavy_module():
    # Every command's parser is built (``--help`` of each), through main() as the
    # console script runs it.
    loaded, commands = _fresh(
        "import contextlib, io, json, sys\nfrom auv_control.cli.app import build_parser, main\n"
        "commands = sorted(build_parser()._subparsers._group_actions[0].choices)\n"
        "for argv in [['--help']] + [[c, '--help'] for c in commands]:\n"
        "    with contextlib.redirect_stdout(io.StringIO()):\n"
        "        try:\n            main(argv)\n        except SystemExit as stop:\n"
        "            assert stop.code == 0, argv\n"
        f"print(json.dumps([sorted(m for m in {HEAVY!r} if m in sys.modules), commands]))"
    )
    assert loaded == []
    assert {"reproduce", "montecarlo", "analyze", "sampled"} <= set(commands)


def test_python_dash_m_help_imports_no_heavy_module():
    # -X importtime lists on stderr every module the process imports.
    done = subprocess.run([sys.executable, "-X", "importtime", "-m", "auv_control", "--help"],
                          capture_output=True, text=True, check=True)
    imported = {line.rsplit("|", 1)[-1].strip() for line in done.stderr.splitlines()
                if line.startswith("import time:")}
    assert "auv_control.cli.app" in imported and "usage: auv-control" in done.stdout
    assert not {name.split(".")[0] for name in imported} & set(HEAVY)
