"""The layer rules: protocol, gate and gait import nothing MicroPython lacks, design imports no MuJoCo."""

import importlib.util
import subprocess
import sys
from pathlib import Path

from needs import unavailable

SRC = str(Path(__file__).resolve().parent.parent / "src")

BLOCK = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in {blocked!r}:
            raise ImportError('blocked for this test: ' + name)
sys.meta_path.insert(0, Block())
sys.path.insert(0, {src!r})
import importlib, os
importlib.import_module('flipwalker.protocol')
importlib.import_module('flipwalker.gate')
for f in sorted(os.listdir(os.path.join({src!r}, 'flipwalker', 'gait'))):
    if f.endswith('.py'):
        importlib.import_module('flipwalker.gait.' + f[:-3])
for name in list(sys.modules):
    if name.split('.')[0] in {blocked!r}:
        raise SystemExit('imported ' + name)
print('ok')
"""

MICROPYTHON_LACKS = ["numpy", "scipy", "mujoco", "fastapi", "dataclasses", "typing", "enum", "pydantic",
                     "matplotlib", "typer"]


def test_protocol_and_gait_import_without_cpython_only_modules():
    code = BLOCK.format(blocked=MICROPYTHON_LACKS, src=SRC)
    out = subprocess.run([sys.executable, "-S", "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_design_imports_without_mujoco():
    code = BLOCK.replace("importlib.import_module('flipwalker.protocol')", "import flipwalker.design")
    out = subprocess.run([sys.executable, "-c", code.format(blocked=["mujoco", "fastapi"], src=SRC)],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


FLOORS = {"paper": 1, "versions": 1, "units": 1, "design": 1, "protocol": 1, "gate": 1, "gait": 2, "sim": 3, "experiments": 4,
          "server": 4, "recording": 4, "envs": 4, "firmware_build": 4, "sitl": 4, "sweeps": 5, "calibration": 5, "report": 5, "cli": 6,
          "__main__": 6}
"""docs/architecture.md's floors, by the first name under flipwalker."""


def _imports(path):
    """The flipwalker modules `path` imports (at the top or inside a function), as dotted names."""
    import ast

    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        found.update(n for n in names if n.startswith("flipwalker."))
    return found


def test_no_import_runs_up_a_floor():
    root = Path(SRC) / "flipwalker"
    up = []
    for path in sorted(root.rglob("*.py")):
        top = path.relative_to(root).parts[0].removesuffix(".py")
        if top == "__init__":
            continue
        assert top in FLOORS, f"{top} has no floor in docs/architecture.md's layout"
        for name in _imports(path):
            target = name.split(".")[1]
            if target in FLOORS and FLOORS[target] > FLOORS[top]:
                up.append(f"{path.relative_to(root)} (floor {FLOORS[top]}) imports {name} (floor {FLOORS[target]})")
    assert not up, "\n".join(up)


def _package_imports():
    """{package: {packages it imports}} over src/flipwalker, by the first name under flipwalker."""
    root = Path(SRC) / "flipwalker"
    graph = {}
    for path in sorted(root.rglob("*.py")):
        top = path.relative_to(root).parts[0].removesuffix(".py")
        if top != "__init__":
            graph.setdefault(top, set()).update(
                n.split(".")[1] for n in _imports(path) if n.split(".")[1] in FLOORS and n.split(".")[1] != top)
    return graph


def _circles(graph):
    """Every package that reaches itself through the imports of `graph`, as 'a -> b -> a'."""
    found = []
    for start in sorted(graph):
        paths = [[start, nxt] for nxt in sorted(graph[start])]
        while paths:
            path = paths.pop()
            if path[-1] == start:
                found.append(" -> ".join(path))
            elif path[-1] not in path[:-1]:
                paths.extend(path + [nxt] for nxt in sorted(graph.get(path[-1], ())))
    return found


def test_no_packages_import_each_other_in_a_circle_on_one_floor_or_across():
    assert not _circles(_package_imports()), _circles(_package_imports())
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == ["a -> b -> c -> a", "b -> c -> a -> b",
                                                                        "c -> a -> b -> c"]


def _classes_and_calls(root):
    """(subclasses of Twin as 'path: Class', modules that call mujoco.mj_step) over the .py under `root`."""
    import ast

    subclasses, steppers = [], set()
    for path in sorted(Path(root).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef) and any(getattr(b, "id", getattr(b, "attr", None)) == "Twin"
                                                      for b in node.bases):
                subclasses.append(f"{path.relative_to(root)}: {node.name}")
            if isinstance(node, ast.Attribute) and node.attr == "mj_step":
                steppers.add(str(path.relative_to(root)))
    return subclasses, steppers


def test_twin_is_subclassed_nowhere_and_only_the_physics_steps_mujoco():
    subclasses, steppers = _classes_and_calls(Path(SRC) / "flipwalker")
    assert not subclasses and steppers == {"sim/physics.py"}, (subclasses, steppers)
    tests_subclasses, _ = _classes_and_calls(Path(__file__).resolve().parent)
    assert not tests_subclasses, tests_subclasses


MAX_FUNCTION_LINES = 80
TEMPLATES = {"sim/model.py": {"robot_xml"}}  # MJCF written out as it reads: a template, not logic


def _long_functions(root, limit=MAX_FUNCTION_LINES):
    """['path:function (n lines)'] for every function under `root` longer than `limit` lines, templates aside."""
    import ast

    found = []
    for path in sorted(Path(root).rglob("*.py")):
        where = str(path.relative_to(root))
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.name not in TEMPLATES.get(where, ()):
                n = node.end_lineno - node.lineno + 1
                if n > limit:
                    found.append(f"{where}:{node.name} ({n} lines)")
    return found


def test_no_function_in_src_is_over_80_lines(tmp_path):
    assert not _long_functions(Path(SRC) / "flipwalker"), _long_functions(Path(SRC) / "flipwalker")
    body = "".join(f"    x{i} = {i}\n" for i in range(MAX_FUNCTION_LINES))
    (tmp_path / "long.py").write_text("def long():\n" + body)  # one line too many: the def line
    (tmp_path / "fits.py").write_text("def fits():\n" + body[body.index("\n") + 1:])
    assert _long_functions(tmp_path) == [f"long.py:long ({MAX_FUNCTION_LINES + 1} lines)"]


MAX_LINES = 400
"""The issue's bound on one module: past it, a module does more than one job and is split along them."""


def _too_long(root, limit=MAX_LINES):
    """['path (n lines)'] for every .py under `root` longer than `limit` lines."""
    found = []
    for path in sorted(Path(root).rglob("*.py")):
        n = len(path.read_text().splitlines())
        if n > limit:
            found.append(f"{path.relative_to(root)} ({n} lines)")
    return found


def test_no_module_in_src_is_over_400_lines(tmp_path):
    assert not _too_long(Path(SRC) / "flipwalker"), _too_long(Path(SRC) / "flipwalker")
    (tmp_path / "pkg").mkdir()
    (tmp_path / "pkg" / "big.py").write_text("x = 1\n" * (MAX_LINES + 1))  # the check sees one line too many
    (tmp_path / "pkg" / "fits.py").write_text("x = 1\n" * MAX_LINES)
    assert _too_long(tmp_path) == [f"pkg/big.py ({MAX_LINES + 1} lines)"]


def test_ruff_finds_nothing_in_the_tree():
    # pyproject's [tool.ruff] (its default rules, named): the codes the tree's noqa comments name
    if importlib.util.find_spec("ruff") is None:
        unavailable("ruff (the dev extra) is not installed")
    root = Path(SRC).parent
    out = subprocess.run([sys.executable, "-m", "ruff", "check", "--no-cache", str(root)], capture_output=True,
                         text=True, cwd=root)
    assert out.returncode == 0, out.stdout + out.stderr
