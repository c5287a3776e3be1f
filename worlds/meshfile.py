"""Triangle meshes from files: BoB robotics' ant-world ``.bin``, the same mesh as MATLAB ``.mat``,
and OBJ/PLY/glTF/STL/OFF through trimesh, as triangle soups with a colour (or texture) per triangle."""

from __future__ import annotations

import dataclasses
import os
import zlib
from pathlib import Path

import numpy as np

MAX_MESH_TRIANGLES = 2_000_000  # a phone or lidar scan decimated for rendering has well under this
MAX_WORLD_TRIANGLES = 2 * MAX_MESH_TRIANGLES  # all of a world's meshes together (96 bytes a triangle read)
MAX_COORDINATE_M = 10_000.0  # a mesh vertex further from the world's origin than this is a unit slip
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
    if kind == "bob":  # the triangles a BoB file holds follow from its size: refused before it is read
        _triangles_within_limit(path, size // _BOB_ROW)
    soups = {"bob": _read_bob, "mat": _read_mat, "trimesh": _read_trimesh}[kind](path)
    total = sum(len(s) for s in soups)
    if total == 0:
        raise MeshFileError(path, "holds no triangles")
    _triangles_within_limit(path, total)
    for soup in soups:
        bad = ~np.isfinite(soup.triangles).all(axis=(1, 2))
        if bad.any():
            raise MeshFileError(path, f"triangle {int(np.argmax(bad))} has a NaN or infinite coordinate")
        if not (np.isfinite(soup.colours).all() and soup.colours.min() >= 0 and soup.colours.max() <= 1):
            raise MeshFileError(path, "colours must be finite and lie in [0, 1]")
    return soups


def _triangles_within_limit(path: Path, count: int) -> None:
    if count > MAX_MESH_TRIANGLES:
        raise MeshFileError(
            path,
            f"holds {count:,} triangles, above the limit {MAX_MESH_TRIANGLES:,} (worlds.meshfile.MAX_MESH_TRIANGLES)",
        )


def bob_triangles(path) -> int | None:
    """The triangles a BoB ant-world file holds, from its size alone (None: not a whole number)."""
    size = Path(path).stat().st_size
    return None if size % _BOB_ROW else size // _BOB_ROW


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


# What the variables of a mesh within MAX_MESH_TRIANGLES inflate to, twice over for any others:
# a compressed .mat inflating past this is refused before scipy inflates it in memory.
MAX_MAT_INFLATED_BYTES = 2 * _BOB_ROW * MAX_MESH_TRIANGLES
_MI_COMPRESSED = 15


def _mat_inflated_bytes(path: Path, limit: int) -> int:
    """The bytes a MATLAB v5 file's elements take once inflated, counted by inflating its
    compressed ones a piece at a time (never the whole in memory), stopping once over ``limit``."""
    with open(path, "rb") as fh:
        header = fh.read(128)
        if len(header) < 128 or header[126:128] not in (b"IM", b"MI"):
            return path.stat().st_size  # v4 (never compressed) or not MATLAB: scipy says which
        order = "<" if header[126:128] == b"IM" else ">"
        total = 0
        while total <= limit and len(tag := fh.read(8)) == 8:
            kind, size = np.frombuffer(tag, f"{order}u4")
            if kind >> 16:  # a small element: type and size in the first word, data in the second
                total += 8
                continue
            if kind != _MI_COMPRESSED:
                total += int(size)
                fh.seek(int(size) + (-int(size) % 8), 1)
                continue
            inflate, left = zlib.decompressobj(), int(size)
            while left > 0 and total <= limit:
                piece = fh.read(min(left, 1 << 16))
                if not piece:
                    break
                left -= len(piece)
                total += len(inflate.decompress(piece, 1 << 20))
                while inflate.unconsumed_tail and total <= limit:
                    total += len(inflate.decompress(inflate.unconsumed_tail, 1 << 20))
    return total


def _read_mat(path: Path) -> list[Soup]:
    """The MATLAB form of the same mesh: variables X, Y, Z (triangles x 3 vertices) and colp
    (triangles x 3 colour channels, or triangles x 1 grey), real numbers."""
    import scipy.io

    try:
        inflated = _mat_inflated_bytes(path, MAX_MAT_INFLATED_BYTES)
    except zlib.error as exc:
        raise MeshFileError(path, f"is not a readable MATLAB file (a compressed variable is damaged: {exc})") from None
    if inflated > MAX_MAT_INFLATED_BYTES:
        raise MeshFileError(
            path,
            f"inflates to more than {MAX_MAT_INFLATED_BYTES:,} bytes, more than a mesh within the limit of "
            f"{MAX_MESH_TRIANGLES:,} triangles needs (worlds.meshfile.MAX_MAT_INFLATED_BYTES)",
        )
    try:
        data = scipy.io.loadmat(path)
    except NotImplementedError:
        raise MeshFileError(path, "is a MATLAB v7.3 (HDF5) file; save it with -v7 or earlier") from None
    except (ValueError, TypeError, OSError, scipy.io.matlab.MatReadError) as exc:
        raise MeshFileError(path, f"is not a readable MATLAB file ({exc or type(exc).__name__})") from None
    missing = [k for k in ("X", "Y", "Z", "colp") if k not in data]
    if missing:
        present = sorted(k for k in data if not k.startswith("__"))
        raise MeshFileError(
            path,
            f"lacks the variables {', '.join(missing)} (it has: {', '.join(present) or 'none'}); need X, Y, Z, colp",
        )
    complex_ = [k for k in ("X", "Y", "Z", "colp") if np.iscomplexobj(data[k])]
    if complex_:
        raise MeshFileError(path, f"{', '.join(complex_)} hold complex numbers; coordinates and colours are real")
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

    resolver = _regular_files_resolver(path)
    try:
        loaded = trimesh.load(path, force="scene", process=False, resolver=resolver)
    except Exception as exc:  # trimesh raises many kinds for a malformed file
        if resolver.refused:
            raise MeshFileError(path, resolver.refused[0]) from None
        raise MeshFileError(path, f"trimesh could not read it ({type(exc).__name__}: {exc})") from None
    if resolver.refused:  # trimesh reads on without a file it could not get: say so, never skip it
        raise MeshFileError(path, resolver.refused[0])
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


def _regular_files_resolver(path: Path):
    """trimesh's resolver for the files a mesh names (glTF buffers, OBJ materials, textures),
    which opens only regular files within the mesh file's size limit: a FIFO would block the
    read forever, a device never end. What it refuses is kept in ``refused``."""
    from trimesh.resolvers import FilePathResolver

    class RegularFiles(FilePathResolver):
        def __init__(self, source: str):
            super().__init__(source)
            self.refused: list[str] = []

        def get(self, name: str):
            for candidate in (name.strip(), name.strip().lstrip("/"), os.path.split(name)[-1]):
                try:
                    found = self.absolute(candidate)
                except ValueError:
                    continue
                if found.exists() or found.is_symlink():
                    problem = (
                        "is not a regular file (a FIFO or a device is never read)"
                        if not found.is_file()
                        else f"is {found.stat().st_size:,} bytes, above the limit {MAX_MESH_FILE_BYTES:,}"
                        if found.stat().st_size > MAX_MESH_FILE_BYTES
                        else None
                    )
                    if problem:
                        self.refused.append(f"the file {name!r} it names ({found}) {problem}")
                        raise ValueError(self.refused[-1])
                    break
            return super().get(name)

    return RegularFiles(str(path))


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
