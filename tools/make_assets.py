"""Authoring aid: writes the photographic textures in assets/ from images that scikit-image's
wheel ships (public domain or CC0), so nothing is downloaded at run time. The PNGs and
assets/README.md are committed; rerun only to regenerate them:

    .venv/bin/python -m pip install scikit-image==0.26.0 && .venv/bin/python tools/make_assets.py
"""

from pathlib import Path

import cv2

ROOT = Path(__file__).resolve().parents[1] / "assets"
SIZE = 128
# name: (scikit-image file, crop as fractions (top, bottom, left, right), what it is for, licence)
SOURCES = {
    "brick": ("brick.png", (0.0, 1.0, 0.0, 1.0), "brick walls", "CC0 (CC0Textures Bricks25), via scikit-image"),
    "gravel": (
        "gravel.png",
        (0.0, 1.0, 0.0, 1.0),
        "concrete, ground, aggregate",
        "CC0 (CC0Textures Gravel04), via scikit-image",
    ),
    "grass": ("grass.png", (0.0, 1.0, 0.0, 1.0), "lawns", "CC0, via scikit-image"),
    "text": ("text.png", (0.0, 1.0, 0.0, 1.0), "notices, printed pages", "public domain, via scikit-image"),
    "photo_coffee": ("coffee.png", (0.0, 1.0, 0.1, 0.9), "posters", "CC0 (Rachel Michetti), via scikit-image"),
    "photo_rocket": ("rocket.jpg", (0.0, 1.0, 0.2, 0.8), "posters", "public domain (SpaceX), via scikit-image"),
    "photo_astronaut": ("astronaut.png", (0.0, 1.0, 0.0, 1.0), "posters", "public domain (NASA), via scikit-image"),
}


def main() -> None:
    import skimage

    data = Path(skimage.__file__).parent / "data"
    ROOT.mkdir(exist_ok=True)
    rows = []
    for name, (file, (top, bottom, left, right), use, licence) in SOURCES.items():
        image = cv2.imread(str(data / file), cv2.IMREAD_GRAYSCALE)
        h, w = image.shape
        crop = image[int(top * h) : int(bottom * h), int(left * w) : int(right * w)]
        side = min(crop.shape)
        crop = crop[:side, :side]
        out = cv2.resize(crop, (SIZE, SIZE), interpolation=cv2.INTER_AREA)
        cv2.imwrite(str(ROOT / f"{name}.png"), out)
        rows.append(f"| `{name}.png` | scikit-image {skimage.__version__} `skimage/data/{file}` | {use} | {licence} |")
    (ROOT / "README.md").write_text(
        '# assets\n\nPhotographic textures for `texture = "photo"` materials (`image = NAME`), 128 x 128 gray, made '
        "by `tools/make_assets.py` from images scikit-image ships (centre square, area-resized). The material's "
        "colour tints them and its `contrast` scales their swing, as for the procedural textures.\n\n"
        "| file | source | used for | licence |\n|---|---|---|---|\n" + "\n".join(rows) + "\n"
    )


if __name__ == "__main__":
    main()
