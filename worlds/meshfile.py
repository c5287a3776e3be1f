"""Triangle meshes from files: BoB robotics' ant-world ``.bin``, the same mesh as MATLAB ``.mat``,
and OBJ/PLY/glTF/STL/OFF through trimesh, as triangle soups with a colour (or texture) per triangle."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

MAX_MESH_TRIANGLES = 2_000_000  # a phone or lidar scan decimated for rendering has well under this
MAX_MESH_FILE_BYTES = 1 << 30  # 1 GiB: a mesh file larger than this is refused before it is read
FORMATS = ("auto", "bob", "mat", "trimesh")
TRIMESH_SUFFIXES = (".obj", ".ply", ".glb", ".gltf", ".stl", ".off")
_BOB_ROW = 12 * 8  # bytes per triangle: 9 float64 coordinates and 3 float64 colour channels


class MeshFileError(ValueError):
    """A mesh file that cannot be used, naming the file and what is wrong."""

    def __init__(self, path, message: str):
        super().__init__(f"{path}: {message}")
        self.path = str(path)


@dataclasses.dataclass(frozen=True, eq=False)
class Soup:
    """Triangles (n, 3, 3) in metres with a colour per triangle (n, 3) in [0, 1]; a textured soup
    also has texture coordinates (n, 3, 2) into ``texture`` (h, w, 3) uint8, which its colours
    multiply."""

    triangles: np.ndarray
    colours: np.ndarray
    uv: np.ndarray | None = None
    texture: np.ndarray | None = None

    def __len__(self) -> int:
        return len(self.triangles)


def format_of(path, format: str = "auto") -> str:
    """The reader a file takes: ``format``, or from its suffix when ``"auto"``."""
    if format not in FORMATS:
        raise MeshFileError(path, f"format {format!r} is not known; choose one of: {', '.join(FORMATS)}")
    if format != "auto":
        return format
    suffix = Path(path).suffix.lower()
    if suffix == ".bin":
        return "bob"
    if suffix == ".mat":
        return "mat"
    if suffix in TRIMESH_SUFFIXES:
        return "trimesh"
    raise MeshFileError(
        path, f"suffix {suffix!r} names no mesh format (.bin, .mat, {', '.join(TRIMESH_SUFFIXES)}); give format"
    )


def read_mesh(path, *, format: str = "auto") -> list[Soup]:
    """The soups of a mesh file (one, or one per texture for a textured trimesh file), checked:
    finite coordinates, colours in [0, 1], at most ``MAX_MESH_TRIANGLES`` triangles."""
    path = Path(path)
    if not path.is_file():
        raise MeshFileError(path, "no such file" if not path.exists() else "is not a regular file")
    size = path.stat().st_size
    if size > MAX_MESH_FILE_BYTES:
        raise MeshFileError(
            path, f"is {size:,} bytes, above the limit {MAX_MESH_FILE_BYTES:,} (worlds.meshfile.MAX_MESH_FILE_BYTES)"
        )
    kind = format_of(path, format)
    soups = {"bob": _read_bob, "mat": _read_mat, "trimesh": _read_trimesh}[kind](path)
    total = sum(len(s) for s in soups)
    if total == 0:
        raise MeshFileError(path, "holds no triangles")
    if total > MAX_MESH_TRIANGLES:
        raise MeshFileError(
            path,
            f"holds {total:,} triangles, above the limit {MAX_MESH_TRIANGLES:,} (worlds.meshfile.MAX_MESH_TRIANGLES)",
        )
    for soup in soups:
        bad = ~np.isfinite(soup.triangles).all(axis=(1, 2))
        if bad.any():
            raise MeshFileError(path, f"triangle {int(np.argmax(bad))} has a NaN or infinite coordinate")
        if not (np.isfinite(soup.colours).all() and soup.colours.min() >= 0 and soup.colours.max() <= 1):
            raise MeshFileError(path, "colours must be finite and lie in [0, 1]")
    return soups


def _read_bob(path: Path) -> list[Soup]:
    """BoB's ant-world layout: little-endian float64, column-major; for each of X, Y, Z, for each
    of the 3 vertices, n values (triangle order); then 3 colour columns of n values."""
    size = path.stat().st_size
    if size % _BOB_ROW:
        raise MeshFileError(
            path,
            f"is {size:,} bytes, not a whole number of triangles: the ant-world layout is 12 x 8 bytes x n "
            "(X, Y, Z of 3 vertices and 3 colour channels, float64); the file may be truncated",
        )
    n = size // _BOB_ROW
    data = np.fromfile(path, dtype="<f8")
    triangles = np.ascontiguousarray(data[: 9 * n].reshape(3, 3, n).transpose(2, 1, 0))
    colours = np.ascontiguousarray(data[9 * n :].reshape(3, n).T)
    return [Soup(triangles, colours)]


def _read_mat(path: Path) -> list[Soup]:
    """The MATLAB form of the same mesh: variables X, Y, Z (triangles x 3 vertices) and colp
    (triangles x 3 colour channels, or triangles x 1 grey)."""
    import scipy.io

    try:
        data = scipy.io.loadmat(path)
    except NotImplementedError:
        raise MeshFileError(path, "is a MATLAB v7.3 (HDF5) file; save it with -v7 or earlier") from None
    except (ValueError, TypeError, OSError) as exc:
        raise MeshFileError(path, f"is not a readable MATLAB file ({exc})") from None
    missing = [k for k in ("X", "Y", "Z", "colp") if k not in data]
    if missing:
        present = sorted(k for k in data if not k.startswith("__"))
        raise MeshFileError(
            path,
            f"lacks the variables {', '.join(missing)} (it has: {', '.join(present) or 'none'}); need X, Y, Z, colp",
        )
    try:
        xyz = [np.asarray(data[k], dtype=np.float64) for k in ("X", "Y", "Z")]
        colp = np.asarray(data["colp"], dtype=np.float64)
    except (TypeError, ValueError):
        raise MeshFileError(path, "X, Y, Z and colp must be numeric arrays") from None
    if any(a.ndim != 2 or a.shape[1] != 3 for a in xyz) or not xyz[0].shape == xyz[1].shape == xyz[2].shape:
        shapes = ", ".join(f"{k} {a.shape}" for k, a in zip("XYZ", xyz))
        raise MeshFileError(path, f"X, Y and Z must each be triangles x 3 vertices of one shape; got {shapes}")
    n = len(xyz[0])
    if colp.ndim == 1:
        colp = colp[:, None]
    if colp.shape not in ((n, 3), (n, 1)):
        raise MeshFileError(path, f"colp must be {n} x 3 (or {n} x 1 grey); got {colp.shape}")
    return [Soup(np.ascontiguousarray(np.stack(xyz, axis=-1)), np.ascontiguousarray(np.broadcast_to(colp, (n, 3))))]


def _read_trimesh(path: Path) -> list[Soup]:
    """Any file trimesh reads, flattened with its scene's transforms: a face's colour is its face
    colour, or the mean of its vertices' colours (MuJoCo has no vertex colours, so a colour stays
    per triangle); a textured mesh keeps its texture coordinates and image."""
    import trimesh

    try:
        loaded = trimesh.load(path, force="scene", process=False)
    except Exception as exc:  # trimesh raises many kinds for a malformed file
        raise MeshFileError(path, f"trimesh could not read it ({type(exc).__name__}: {exc})") from None
    soups = []
    for mesh in loaded.dump():
        if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
            continue
        triangles = np.asarray(mesh.vertices, np.float64)[mesh.faces]
        visual = mesh.visual
        if visual.kind == "texture" and _texture_image(visual) is not None:
            uv = np.asarray(visual.uv, np.float64)[mesh.faces]
            colour = _material_colour(visual.material)
            soups.append(Soup(triangles, np.tile(colour, (len(triangles), 1)), uv, _texture_image(visual)))
            continue
        if visual.kind == "texture":
            colours = np.tile(_material_colour(visual.material), (len(triangles), 1))
        elif visual.kind == "vertex":
            colours = np.asarray(visual.vertex_colors, np.float64)[mesh.faces, :3].mean(axis=1) / 255.0
        elif visual.kind == "face":
            colours = np.asarray(visual.face_colors, np.float64)[:, :3] / 255.0
        else:
            colours = np.full((len(triangles), 3), 0.5)
        soups.append(Soup(triangles, colours))
    return soups


def _texture_image(visual) -> np.ndarray | None:
    material = visual.material
    image = getattr(material, "image", None) or getattr(material, "baseColorTexture", None)
    if image is None or visual.uv is None:
        return None
    return np.asarray(image.convert("RGB"), np.uint8)


def _material_colour(material) -> np.ndarray:
    for name in ("main_color", "baseColorFactor", "diffuse"):
        value = getattr(material, name, None)
        if value is not None:
            rgb = np.asarray(value, np.float64)[:3]
            return rgb / 255.0 if rgb.max() > 1 else rgb
    return np.ones(3)


def transform_soups(soups: list[Soup], *, scale: float, yaw_deg: float, offset) -> list[Soup]:
    """Soups scaled about the origin, turned ``yaw_deg`` clockwise seen from above (a compass
    turn), then moved by ``offset`` (x, y, z metres)."""
    f = np.radians(yaw_deg)
    c, s = np.cos(f), np.sin(f)
    rot = np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    out = []
    for soup in soups:
        tris = soup.triangles * scale @ rot.T + np.asarray(offset, np.float64)
        out.append(dataclasses.replace(soup, triangles=tris))
    return out
