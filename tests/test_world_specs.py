"""Bad world specs fail with messages that name the file, the field, the value and what is allowed."""

import copy
import tomllib
from pathlib import Path

import pytest

import worlds
from worlds.spec import WorldSpecError
from worlds.specload import BUILTIN_DIR

BASE = tomllib.loads((BUILTIN_DIR / "glc_f2.toml").read_text())


def load(tmp_path, edit):
    data = copy.deepcopy(BASE)
    edit(data)
    path = tmp_path / "bad.toml"
    path.write_text(_dump(data))
    return worlds.load_world(path)


def _dump(data) -> str:
    """A minimal TOML writer for the test specs (inline tables and arrays only)."""

    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, (int, float)):
            return repr(v)
        if isinstance(v, str):
            return '"' + v.replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return "{ " + ", ".join(f"{k} = {value(x)}" for k, x in v.items()) + " }"

    return "\n".join(f"{k} = {value(v)}" for k, v in data.items()) + "\n"


CASES = [
    ("unknown key", lambda d: d.update(colour="red"), "bad.toml: colour: unknown key"),
    ("unknown nested key", lambda d: d["spaces"][0].update(hieght=2.0), "spaces[0].hieght: unknown key"),
    ("wrong type", lambda d: d["spaces"][0].update(height="tall"), "spaces[0].height: must be a number; got 'tall'"),
    (
        "negative size",
        lambda d: d["repeat"][0]["object"].update(size=[0.9, -0.05, 2.1]),
        "repeat[0].object.size: [0.9, -0.05, 2.1] must be positive",
    ),
    (
        "object outside the shell",
        lambda d: d["repeat"][0]["object"].update(position=[2.5, 5.0]),
        "puts its 0.9 x 0.05 m footprint outside every space",
    ),
    (
        "node collides with geometry",
        lambda d: d["repeat"].append(
            {
                "count": 1,
                "step": [0.0, 0.0],
                "object": {"type": "pillar", "name": "post", "position": [3.0, 1.1], "size": [0.1, 0.1, 2.0]},
            }
        ),
        "node (transect 3, point 1) at [3.000, 1.100, 1.28] collides with post_1/0",
    ),
    (
        "overlapping regions",
        lambda d: d["survey"]["regions"].append({"name": "again", "transects": [5, 6], "points": [100, 120]}),
        "overlaps region 'centre' at transect 5, point 100",
    ),
    (
        "unknown furniture type",
        lambda d: d["repeat"][0]["object"].update(type="sofa"),
        "'sofa' is not a furniture type",
    ),
    (
        "undefined material",
        lambda d: d["repeat"][0]["object"].update(material="gold"),
        "material 'gold' is not defined",
    ),
    (
        "clutter level out of range",
        lambda d: d["clutter"].update(level=1.5),
        "clutter.level: 1.5 is out of range; allowed: 0.0..1.0",
    ),
    (
        "bad wall side",
        lambda d: d["clutter"]["zones"][0].update(side="up"),
        "'up' is not allowed; choose one of: north",
    ),
    ("camera above the ceiling", lambda d: d["spaces"][0].update(height=1.2), "1.28 m is not below space 'corridor'"),
    (
        "opening beyond its wall",
        lambda d: d["spaces"][0].update(openings=[{"wall": "north", "start": 29.5, "width": 1.0, "top": 2.0}]),
        "the north wall is 30.000 m long",
    ),
    ("bad region span", lambda d: d["survey"]["regions"][0].update(points=[5, 2]), "must be [first, last]"),
    ("node outside every space", lambda d: d["survey"].update(origin=[3.0, 5.0]), "is outside every space"),
    ("too many lights", lambda d: d["lights"][0].update(count=9), "9 lights; at most 8"),
    (
        "bad parameter",
        lambda d: d["repeat"][0]["object"].update(params={"windows": 1.0}),
        "params.windows: unknown parameter for door (allowed: window, dressing)",
    ),
    (
        "trajectory outside",
        lambda d: d["trajectories"][0].update(waypoints=[[1.0, 1.1], [40.0, 1.1]]),
        "trajectories[0].waypoints[1]: [40.0, 1.1] is outside every space",
    ),
    # geometry no real world has
    ("a space of 1e300 m", lambda d: d["spaces"][0].update(max=[1e300, 2.4]), "is not a plausible length"),
    ("a tiny pitch", lambda d: d["survey"].update(pitch=1e-6), "survey.pitch: 1e-06 m is not a plausible length"),
    (
        "a tiny texture",
        lambda d: d["materials"]["wall"].update(texture="noise", texture_size=1e-300),
        "materials.wall.texture_size: 1e-300 m is not a plausible length",
    ),
    ("an object at z = 1000", lambda d: d["repeat"][0]["object"].update(z=1000.0), "at or above the ceiling"),
    (
        "a light outside every space",
        lambda d: d["lights"][0].update(position=[3.0, 50.0, 2.5]),
        "lights[0].position: [3.0, 50.0, 2.5] is outside every space",
    ),
    (
        "identical furniture",
        lambda d: d.setdefault("objects", []).extend(
            [{"type": "bench", "name": f"b{k}", "position": [10.0, 1.0]} for k in (1, 2)]
        ),
        "(b2): is identical to objects[",
    ),
    (
        "a repeated waypoint",
        lambda d: d["trajectories"][0].update(waypoints=[[1.0, 1.2], [1.0, 1.2], [20.0, 1.2]]),
        "repeats the waypoint before it",
    ),
    # limits (worlds/README.md): beyond them a typo is likelier than a world
    (
        "a million repeats",
        lambda d: d["repeat"][0].update(count=1_000_000),
        "repeat[0].count: 1000000 is above the limit 10000 (worlds.spec.MAX_REPEAT_COUNT)",
    ),
    ("a million lights", lambda d: d["lights"][0].update(count=1_000_000), "above the limit 10000"),
    (
        "clutter without end",
        lambda d: d["clutter"].update(max_objects=100_000),
        "clutter.max_objects: 100000 is above the limit 5000 (worlds.spec.MAX_CLUTTER_OBJECTS)",
    ),
    (
        "a survey of 10^12 nodes",
        lambda d: d["survey"]["regions"][0].update(transects=[1, 10**6], points=[1, 10**6]),
        "ask for 1,000,000,000,000 nodes, above the limit 500,000",
    ),
]


@pytest.mark.parametrize("label, edit, words", CASES, ids=[c[0] for c in CASES])
def test_bad_spec_is_refused_with_a_clear_message(tmp_path, label, edit, words):
    with pytest.raises(WorldSpecError) as info:
        load(tmp_path, edit)
    message = str(info.value)
    assert words in message, message
    assert str(tmp_path / "bad.toml") in message


def test_unchanged_base_loads(tmp_path):
    assert load(tmp_path, lambda d: None).name == "glc_f2"


def test_syntax_errors_and_missing_files(tmp_path):
    bad = tmp_path / "broken.toml"
    bad.write_text("name = 'x\n")
    with pytest.raises(WorldSpecError, match="broken.toml: \\(syntax\\): not valid TOML"):
        worlds.load_world(bad)
    with pytest.raises(ValueError, match="neither a built-in"):
        worlds.load_world("no_such_world")


def test_extends_replaces_top_level_keys(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text('extends = "glc_f2"\nname = "mine"\nseed = 4\n')
    w = worlds.load_world(path)
    assert w.name == "mine" and w.seed == 4 and w.spaces == worlds.load_world("glc_f2").spaces


def test_extends_merges_named_entries_and_tables_key_by_key(tmp_path, capsys):
    from sim.cli import main

    lab = worlds.load_world("lab", check=False)
    names = [o.name for o in lab.objects]
    shelf = next(o for o in lab.objects if o.name == "bookshelf_sw")
    path = tmp_path / "mine.toml"
    path.write_text(
        'extends = "lab"\nname = "mine"\n[clutter]\nlevel = 0.8\n'
        '[[objects]]\ntype = "block"\nname = "crate"\nposition = [3.0, 3.0]\nsize = [0.4, 0.4, 0.4]\n'
        'material = "steel"\n'
        f'[[objects]]\nname = "bookshelf_sw"\nposition = [{shelf.position[0] + 0.2}, {shelf.position[1]}]\n'
        f'[[objects]]\nname = "{names[1]}"\nremove = true\n'
    )
    mine = worlds.load_world(path, check=False)
    got = [o.name for o in mine.objects]
    assert sorted(got) == sorted([n for n in names if n != names[1]] + ["crate"])  # one added, one removed
    moved = next(o for o in mine.objects if o.name == "bookshelf_sw")
    assert moved.position[0] == pytest.approx(shelf.position[0] + 0.2) and moved.type == shelf.type
    assert moved.size == shelf.size  # only the keys given change
    assert mine.clutter == 0.8 and mine.clutter_areas == lab.clutter_areas  # [clutter] merged key by key
    assert main(["world", "check", str(path), "--explain"]) == 0
    out = capsys.readouterr().out
    assert "objects: crate added" in out and f"objects: {names[1]} removed" in out
    assert "objects[bookshelf_sw].position:" in out and "clutter.level: 0.3 -> 0.8" in out


def test_extends_replace_and_bad_remove(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(
        'extends = "lab"\nname = "mine"\n[[objects]]\nname = "bookshelf_sw"\nreplace = true\n'
        'type = "block"\nposition = [1.0, 1.0]\nsize = [0.3, 0.3, 0.3]\nmaterial = "steel"\n'
    )
    replaced = next(o for o in worlds.load_world(path, check=False).objects if o.name == "bookshelf_sw")
    assert replaced.type == "block"
    path.write_text('extends = "lab"\nname = "mine"\n[[objects]]\nname = "no_such"\nremove = true\n')
    with pytest.raises(WorldSpecError, match=r"mine.toml: objects\[no_such\]: remove names no entry .*bookshelf_sw"):
        worlds.load_world(path, check=False)
    path.write_text('extends = "lab"\nname = "mine"\n[[objects]]\nname = "bookshelf_sw"\nremove = false\n')
    with pytest.raises(WorldSpecError, match=r"objects\[bookshelf_sw\]\.remove: must be true"):
        worlds.load_world(path, check=False)
    region = '[survey]\nregions = [{ name = "part", transects = [18, 21], points = [10, 17] }]\n'
    path.write_text('extends = "lab"\nname = "mine"\n' + region)
    assert [r.name for r in worlds.load_world(path, check=False).survey.regions] == ["lab", "part"]  # merged
    path.write_text('extends = "lab"\nname = "mine"\nreplace = ["survey.regions"]\n' + region)
    assert [r.name for r in worlds.load_world(path, check=False).survey.regions] == ["part"]  # its own only
    path.write_text('extends = "lab"\nname = "mine"\nreplace = ["lights"]\n' + region)
    with pytest.raises(WorldSpecError, match=r"mine.toml: replace: 'lights' names no field this spec sets"):
        worlds.load_world(path, check=False)


@pytest.mark.parametrize(
    "extends, words",
    [
        ("/dev/zero", "'/dev/zero' is an absolute path"),
        ("../outside.toml", "'../outside.toml' leads outside the spec's folder"),
        ("missing.toml", "'missing.toml' is neither a built-in world"),
    ],
)
def test_extends_takes_builtin_names_and_paths_inside_the_specs_folder(tmp_path, extends, words):
    (tmp_path / "outside.toml").write_text('extends = "lab"\n')
    folder = tmp_path / "specs"
    folder.mkdir()
    child = folder / "child.toml"
    child.write_text(f'extends = "{extends}"\nname = "child"\n')
    with pytest.raises(WorldSpecError, match="child.toml: extends: " + words.replace("(", "\\(")):
        worlds.load_world(child)
    (folder / "parts").mkdir()
    (folder / "parts" / "base.toml").write_text('extends = "lab"\nname = "base"\n')
    child.write_text('extends = "parts/base.toml"\nname = "child"\n')
    assert worlds.load_world(child).name == "child"


def test_spec_files_must_be_small_regular_utf8_files(tmp_path):
    bom = tmp_path / "bom.toml"
    bom.write_bytes("\ufeff".encode() + b'extends = "lab"\nname = "bom"\n')
    assert worlds.load_world(bom).name == "bom"  # a byte-order mark is fine
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b'extends = "lab"\nname = "caf\xe9"\n')
    with pytest.raises(WorldSpecError, match="latin.toml: \\(file\\): is not UTF-8 text"):
        worlds.load_world(latin)
    big = tmp_path / "big.toml"
    big.write_text('extends = "lab"\n' + "# padding\n" * 200_000)
    with pytest.raises(WorldSpecError, match="above the limit 1,000,000"):
        worlds.load_world(big)
    folder = tmp_path / "dir.toml"
    folder.mkdir()
    with pytest.raises(WorldSpecError, match="is not a regular file"):
        worlds.load_world(folder)


def test_nodes_outside_every_space_are_summarised(tmp_path):
    with pytest.raises(WorldSpecError) as info:
        load(tmp_path, lambda d: d["survey"].update(origin=[3.0, 5.0]))
    lines = str(info.value).splitlines()
    assert sum("is outside every space" in line for line in lines) == 3
    assert any("more nodes outside every space" in line for line in lines) and len(lines) <= 6


def test_worlds_readme_extends_example_loads_and_checks(tmp_path):
    import re

    text = (Path(__file__).parents[1] / "worlds" / "README.md").read_text()
    section = text.split("## Extending a spec", 1)[1]
    (tmp_path / "mine.toml").write_text(re.search(r"```toml\n(.*?)```", section, re.S).group(1))
    world = worlds.load_world(tmp_path / "mine.toml")
    assert world.clutter == 0.8 and "fume_hood" not in [o.name for o in world.objects]


def test_an_unknown_world_name_gets_the_nearest_built_in():
    with pytest.raises(ValueError, match="world 'lab_coridor' is neither .* did you mean 'lab_corridor'"):
        worlds.load_world("lab_coridor")
