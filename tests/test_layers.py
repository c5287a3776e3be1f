"""The packages' layers point one way: ``worlds`` (declarative scenes) imports neither ``sim`` nor
``scenefam``, and the core ``scenefam`` imports neither ``sim`` nor ``worlds``; ``sim`` builds on
both. Checked on every import statement, deferred ones inside functions included."""

import ast
from pathlib import Path

import numpy as np
import pytest
from builtin_worlds import builtin_params

import worlds
from sim.render.survey import survey_lattice

ROOT = Path(__file__).resolve().parents[1]
FORBIDDEN = {"worlds": ("sim", "scenefam"), "scenefam": ("sim", "worlds")}


def _imports(path: Path):
    for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield node.lineno, alias.name
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            yield node.lineno, node.module


@pytest.mark.parametrize("package", sorted(FORBIDDEN))
def test_a_lower_layer_imports_nothing_above_it(package):
    bad = [
        f"{path.relative_to(ROOT)}:{line} imports {name}"
        for path in sorted((ROOT / package).rglob("*.py"))
        for line, name in _imports(path)
        if name.split(".")[0] in FORBIDDEN[package]
    ]
    assert not bad, "\n".join(bad)


def _cycle(graph: dict[str, set[str]]) -> list[str]:
    """One cycle of ``graph`` (module -> the modules it imports) as a path, or [] if none."""
    state: dict[str, int] = {}  # 1: on the path being walked, 2: finished

    def walk(node, path):
        state[node] = 1
        for nxt in sorted(graph.get(node, ())):
            if state.get(nxt) == 1:
                return path[path.index(nxt) :] + [nxt]
            if nxt not in state and (found := walk(nxt, path + [nxt])):
                return found
        state[node] = 2
        return []

    for start in sorted(graph):
        if start not in state and (found := walk(start, [start])):
            return found
    return []


def test_the_cycle_finder_finds_a_cycle():
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == ["a", "b", "c", "a"]
    assert _cycle({"a": {"b"}, "b": {"c"}, "c": set()}) == []


def test_no_module_of_worlds_imports_itself_through_others():
    """Each file of ``worlds/`` imports only files it does not, in turn, reach: a name is imported
    from where it is defined, and no import, deferred or not, closes a circle."""
    modules = {f"worlds.{p.stem}": p for p in (ROOT / "worlds").glob("*.py") if p.stem != "__init__"}
    graph = {name: {m for _, m in _imports(path) if m in modules and m != name} for name, path in modules.items()}
    assert _cycle(graph) == []


@pytest.mark.parametrize("name", builtin_params())
def test_a_worlds_survey_grid_and_the_cores_lattice_agree(name):
    world = worlds.load_world(name)
    if world.survey is None:
        pytest.skip(f"{name} has no survey lattice")
    grid, lattice = worlds.survey_grid(world), survey_lattice(world)
    assert np.array_equal(grid.transects, lattice.transects) and np.array_equal(grid.points, lattice.points)
    assert np.array_equal(grid.xy, lattice.xy)


def test_one_code_digest_keys_every_cache():
    from sim.codedigest import code_digest

    sensor = code_digest("scenefam/sensor.py", "scenefam/lens.py")
    assert sensor == code_digest("scenefam/lens.py", "scenefam/sensor.py")  # the files, not their order
    assert sensor != code_digest("scenefam/sensor.py") and len(sensor) == 16
    assert code_digest("sim/**/*.py") != code_digest("sim/**/*.py", exclude=("sim/cli/*",))
    with pytest.raises(ValueError, match="match no file"):
        code_digest("scenefam/no_such_module.py")
    # the four caches call it; none keeps a digest of its own
    for module in ("sim/render/jobs.py", "sim/agents/caches.py", "sim/sweep/engine.py", "sim/reproduce.py"):
        text = (ROOT / module).read_text()
        assert "code_digest(" in text and "hashlib.sha256(Path(" not in text, module


def test_the_gl_platforms_old_names_warn_and_still_work():
    import sim.render.gl as gl

    with pytest.warns(DeprecationWarning, match="GL_BACKENDS is deprecated; use sim.render.gl.GL_PLATFORMS"):
        assert gl.GL_BACKENDS == gl.GL_PLATFORMS == ("osmesa", "egl")
    with pytest.warns(DeprecationWarning, match="usable_backends is deprecated; use sim.render.gl.usable_platforms"):
        assert gl.usable_backends is gl.usable_platforms
