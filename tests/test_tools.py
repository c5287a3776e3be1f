"""Authoring scripts reproduce what is committed: tools/write_settings.py regenerates the twelve
built-in setting specs byte for byte (so an edit to one side cannot silently drift from the other)."""

from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_write_settings_regenerates_the_builtin_specs_byte_for_byte(tmp_path):
    source = (ROOT / "tools" / "write_settings.py").read_text()
    target = 'BUILTIN = Path(__file__).resolve().parents[1] / "worlds" / "builtin"'
    assert target in source
    exec(
        compile(source.replace(target, f"BUILTIN = Path({str(tmp_path)!r})"), "write_settings.py", "exec"),
        {"__name__": "write_settings"},
    )
    written = sorted(tmp_path.glob("*.toml"))
    assert len(written) == 12
    for path in written:
        assert path.read_bytes() == (ROOT / "worlds" / "builtin" / path.name).read_bytes(), path.name
