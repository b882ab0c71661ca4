"""Map loaders against independent truth: the shared ROS maps read with PIL and classified by hand,
small synthetic images with hand-computed classes, round trips, and malformed files."""

from __future__ import annotations

import struct
import zlib
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from groundnav import maps
from groundnav.errors import ConfigError, MapError
from groundnav.grid import OccupancyGrid
from groundnav.maps import image, movingai, ros

ROSMAPS = (
    "map_server_testmap/testmap.yaml",
    "nav2_tb3_sandbox/tb3_sandbox.yaml",
    "turtlebot3_world/map.yaml",
    "willow_garage/willow-full-0.05.yaml",
)

GOOD_YAML = {
    "image": "m.pgm",
    "resolution": 0.05,
    "origin": [-1.0, 2.0, 0.0],
    "negate": 0,
    "occupied_thresh": 0.65,
    "free_thresh": 0.196,
}


# ----------------------------------------------------------------- helpers
def write_pgm(path: Path, pixels: list[list[int]] | np.ndarray) -> Path:
    """P5 PGM written byte by byte (independent of PIL); first row is the image's top row."""
    arr = np.asarray(pixels, dtype=np.uint8)
    rows, cols = arr.shape
    path.write_bytes(f"P5\n{cols} {rows}\n255\n".encode("ascii") + arr.tobytes())
    return path


def write_yaml(folder: Path, name: str = "m.yaml", **overrides: object) -> Path:
    """A map_server YAML in ``folder``; an override of None drops the key."""
    doc = {**GOOD_YAML, **overrides}
    doc = {k: v for k, v in doc.items() if v is not None}
    path = folder / name
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def ros_map(tmp_path: Path, pixels: list[list[int]], **overrides: object) -> OccupancyGrid:
    write_pgm(tmp_path / "m.pgm", pixels)
    return ros.load(write_yaml(tmp_path, **overrides))


def hand_classes_default(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(occupied, unknown) for grey v with occupied_thresh 0.65, free_thresh 0.196, negate 0.

    By hand: (255 - v)/255 > 0.65 <=> v < 89.25 <=> v <= 89; (255 - v)/255 < 0.196 <=>
    v > 205.02 <=> v >= 206; everything between is unknown.
    """
    occupied = v <= 89
    free = v >= 206
    return occupied, ~(occupied | free)


def png_claiming(path: Path, width: int, height: int) -> Path:
    """A PNG whose IHDR claims width x height grey pixels, followed by almost no data."""

    def chunk(kind: bytes, data: bytes) -> bytes:
        crc = zlib.crc32(kind + data) & 0xFFFFFFFF
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", crc)

    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)
    idat = zlib.compress(b"\x00" * 16)
    path.write_bytes(
        b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")
    )
    return path


# ----------------------------------------------------------------- golden: shared ROS maps
@pytest.mark.parametrize("name", ROSMAPS)
def test_shared_rosmap_matches_image_classified_by_hand(shared_data: Path, name: str) -> None:
    yaml_path = shared_data / "rosmaps" / name
    meta = yaml.safe_load(yaml_path.read_text())
    assert (meta["occupied_thresh"], meta["free_thresh"], meta["negate"]) == (0.65, 0.196, 0)
    with Image.open(yaml_path.parent / meta["image"]) as im:
        width, height = im.size
        px = np.asarray(im).astype(float)
    grey = px.mean(axis=2) if px.ndim == 3 else px

    grid = ros.load(yaml_path, ignore_yaw=True)  # testmap's origin yaw is 1 rad
    assert grid.shape == (height, width)
    assert grid.resolution == meta["resolution"]
    assert grid.origin == (meta["origin"][0], meta["origin"][1])

    occ, unk = hand_classes_default(grey)
    # image row 0 is the top of the map: grid row rows-1
    np.testing.assert_array_equal(grid.unknown, unk[::-1])
    np.testing.assert_array_equal(grid.occupied, (occ | unk)[::-1])
    top_left_occupied = grey[0, 0] <= 89 or 89 < grey[0, 0] < 206
    assert bool(grid.occupied[height - 1, 0]) == top_left_occupied


def test_shared_rosmaps_are_all_covered(shared_data: Path) -> None:
    found = sorted(
        str(p.relative_to(shared_data / "rosmaps")) for p in shared_data.glob("rosmaps/*/*.yaml")
    )
    assert found == sorted(ROSMAPS)


def test_tb3_sandbox_hand_picked_pixels(shared_data: Path) -> None:
    yaml_path = shared_data / "rosmaps/nav2_tb3_sandbox/tb3_sandbox.yaml"
    with Image.open(yaml_path.with_suffix(".pgm")) as im:
        px = np.asarray(im)
    grid = ros.load(yaml_path)
    free_grid = ros.load(yaml_path, unknown_free=True)
    rows = grid.rows
    for value, occupied, unknown in ((0, True, False), (254, False, False), (205, True, True)):
        y, x = np.argwhere(px == value)[0]
        assert grid.occupied[rows - 1 - y, x] == occupied, value
        assert grid.unknown[rows - 1 - y, x] == unknown, value
        assert free_grid.occupied[rows - 1 - y, x] == (value == 0), value


def test_willow_threshold_boundaries(shared_data: Path) -> None:
    yaml_path = shared_data / "rosmaps/willow_garage/willow-full-0.05.yaml"
    with Image.open(yaml_path.with_suffix(".pgm")) as im:
        px = np.asarray(im)
    grid = ros.load(yaml_path, unknown_free=True)
    rows = grid.rows
    # 89 -> p = 166/255 = 0.651 > 0.65; 90 -> 0.647; 205 -> 50/255 = 0.19608 >= 0.196; 206 free
    for value, occupied, unknown in (
        (89, True, False),
        (90, False, True),
        (205, False, True),
        (206, False, False),
    ):
        y, x = np.argwhere(px == value)[0]
        assert grid.occupied[rows - 1 - y, x] == occupied, value
        assert grid.unknown[rows - 1 - y, x] == unknown, value


def test_testmap_yaw_is_kept_in_metadata_and_refused_by_the_axis_aligned_grid(
    shared_data: Path,
) -> None:
    yaml_path = shared_data / "rosmaps/map_server_testmap/testmap.yaml"
    info = ros.load_metadata(yaml_path)
    assert info.origin == (2.0, 3.0, 1.0)
    assert info.origin_yaw == 1.0
    assert info.image == yaml_path.parent / "testmap.png"
    assert info.mode == "trinary"
    with pytest.raises(MapError, match=r"'origin'.*yaw 1\.0 rad is not supported.*axis-aligned"):
        ros.load(yaml_path)
    with pytest.raises(MapError, match="yaw 1.0 rad"):
        maps.load(yaml_path)
    grid = ros.load(yaml_path, ignore_yaw=True)
    assert grid.origin == (2.0, 3.0)
    assert grid.cell_to_world(0, 0) == pytest.approx((2.05, 3.05))


def test_maps_load_dispatches_yaml(shared_data: Path) -> None:
    yaml_path = shared_data / "rosmaps/turtlebot3_world/map.yaml"
    a = maps.load(yaml_path)
    b = ros.load(yaml_path)
    np.testing.assert_array_equal(a.occupied, b.occupied)
    np.testing.assert_array_equal(a.unknown, b.unknown)
    c = maps.load(yaml_path, unknown_free=True)
    np.testing.assert_array_equal(c.occupied, b.occupied & ~b.unknown)
    np.testing.assert_array_equal(c.unknown, b.unknown)


# ----------------------------------------------------------------- synthetic: thresholds, negate
def test_trinary_default_thresholds(tmp_path: Path) -> None:
    values = [0, 89, 90, 128, 205, 206, 254, 255]
    grid = ros_map(tmp_path, [values])
    assert grid.occupied[0].tolist() == [True, True, True, True, True, False, False, False]
    assert grid.unknown[0].tolist() == [False, False, True, True, True, False, False, False]


@pytest.mark.parametrize("negate", [1, True])
def test_negate_reverses_black_and_white(tmp_path: Path, negate: object) -> None:
    # p = v/255: > 0.65 <=> v >= 166 (165.75); < 0.196 <=> v <= 49 (49.98)
    grid = ros_map(tmp_path, [[0, 49, 50, 165, 166, 255]], negate=negate)
    definitely_occupied = grid.occupied & ~grid.unknown
    assert definitely_occupied[0].tolist() == [False, False, False, False, True, True]
    assert grid.unknown[0].tolist() == [False, False, True, True, False, False]


def test_thresholds_are_strict_inequalities(tmp_path: Path) -> None:
    # v = 204 -> p = 51/255 = 1/5 exactly: not < 0.2, so unknown; v = 205 -> 50/255 < 0.2 free.
    # v = 102 -> p = 153/255 = 3/5 exactly: not > 0.6, so unknown; v = 101 -> 154/255 occupied.
    grid = ros_map(tmp_path, [[101, 102, 204, 205]], occupied_thresh=0.6, free_thresh=0.2)
    assert grid.unknown[0].tolist() == [False, True, True, False]
    assert grid.occupied[0].tolist() == [True, True, True, False]


def test_image_top_row_is_top_of_map(tmp_path: Path) -> None:
    grid = ros_map(tmp_path, [[0, 254, 254], [254, 254, 254]])
    expected = np.array([[False, False, False], [True, False, False]])
    np.testing.assert_array_equal(grid.occupied, expected)
    assert grid.resolution == 0.05
    assert grid.origin == (-1.0, 2.0)
    # the occupied pixel's centre: x = -1 + 0.025, y = 2 + 1.5 * 0.05
    assert grid.is_occupied_at(-0.975, 2.075)
    assert not grid.is_occupied_at(-0.975, 2.025)


def test_rgb_png_channels_are_averaged(tmp_path: Path) -> None:
    # means: (0,0,255) -> 85, p = 0.667 occupied; (255,255,0) -> 170, p = 0.333 unknown;
    # (255,255,240) -> 250, p = 0.0196 free
    rgb = np.array([[[0, 0, 255], [255, 255, 0], [255, 255, 240]]], dtype=np.uint8)
    Image.fromarray(rgb).save(tmp_path / "m.png")
    grid = ros.load(write_yaml(tmp_path, image="m.png"), unknown_free=True)
    assert grid.occupied[0].tolist() == [True, False, False]
    assert grid.unknown[0].tolist() == [False, True, False]


def rgba_png(folder: Path, pixels: list[tuple[int, int, int, int]]) -> None:
    Image.fromarray(np.array([pixels], dtype=np.uint8)).save(folder / "m.png")


def test_trinary_averages_alpha_with_colour(tmp_path: Path) -> None:
    # map_server averages opacity in as a fourth channel in trinary mode:
    # white opaque (255*4)/4 -> p 0 free; white transparent 765/4 = 191.25 -> p 0.25 unknown;
    # black opaque 255/4 = 63.75 -> p 0.75 occupied; black transparent 0 -> p 1 occupied;
    # grey 128 opaque (384 + 255)/4 = 159.75 -> p 0.374 unknown
    rgba_png(
        tmp_path,
        [
            (255, 255, 255, 255),
            (255, 255, 255, 0),
            (0, 0, 0, 255),
            (0, 0, 0, 0),
            (128, 128, 128, 255),
        ],
    )
    grid = ros.load(write_yaml(tmp_path, image="m.png"), unknown_free=True)
    assert grid.occupied[0].tolist() == [False, False, True, True, False]
    assert grid.unknown[0].tolist() == [False, True, False, False, True]


def test_scale_mode_non_opaque_is_unknown(tmp_path: Path) -> None:
    # scale: alpha < 255 -> unknown; else p from RGB only: white free, black occupied,
    # grey 150 -> p = 105/255 = 0.41, between thresholds (graded in ROS) -> unknown here
    rgba_png(
        tmp_path,
        [
            (255, 255, 255, 255),
            (255, 255, 255, 128),
            (0, 0, 0, 255),
            (0, 0, 0, 254),
            (150, 150, 150, 255),
        ],
    )
    grid = ros.load(write_yaml(tmp_path, image="m.png", mode="scale"), unknown_free=True)
    assert grid.occupied[0].tolist() == [False, False, True, False, False]
    assert grid.unknown[0].tolist() == [False, True, False, True, True]


def test_raw_mode_values_are_percentages(tmp_path: Path) -> None:
    # raw: value v in 0..100 is occupancy v/100, > 100 unknown; negate does not apply
    values = [0, 19, 20, 65, 66, 100, 101, 255]
    grid = ros_map(tmp_path, [values], mode="raw", negate=1)
    free_grid = ros.load(tmp_path / "m.yaml", unknown_free=True)
    assert free_grid.occupied[0].tolist() == [False, False, False, False, True, True, False, False]
    assert grid.unknown[0].tolist() == [False, False, True, True, False, False, True, True]


def test_mode_defaults_to_trinary(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", [[0, 205, 254]])
    path = write_yaml(tmp_path)
    assert ros.load_metadata(path).mode == "trinary"
    assert ros.load(path).unknown[0].tolist() == [False, True, False]


@pytest.mark.parametrize(
    ("key", "hint"), [("mdoe", "did you mean 'mode'"), ("max_height", "valid keys")]
)
def test_unknown_keys_are_refused_naming_the_valid_ones(
    tmp_path: Path, key: str, hint: str
) -> None:
    # map_server ignores unknown keys; a typo in the optional `mode` would then load silently
    # as trinary, so groundnav names it
    write_pgm(tmp_path / "m.pgm", [[0, 205, 254]])
    path = write_yaml(tmp_path, **{key: "raw"})
    with pytest.raises(MapError, match=rf"unknown key '{key}'.*{hint}") as info:
        ros.load(path)
    msg = str(info.value)
    assert "\n" not in msg and "image, resolution, origin, negate" in msg and "mode" in msg


def test_nonzero_origin_yaw_is_refused_and_zero_yaw_accepted(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", [[0, 254]])
    with pytest.raises(MapError, match=r"yaw 0\.5 rad is not supported"):
        ros.load(write_yaml(tmp_path, origin=[1.0, 2.0, 0.5]))
    grid = ros.load(write_yaml(tmp_path, origin=[1.0, 2.0, -0.0]))
    assert grid.origin == (1.0, 2.0)
    assert grid.occupied[0].tolist() == [True, False]


def test_absolute_image_path(tmp_path: Path) -> None:
    img = write_pgm(tmp_path / "elsewhere.pgm", [[0, 254]])
    sub = tmp_path / "sub"
    sub.mkdir()
    grid = ros.load(write_yaml(sub, image=str(img)))
    assert grid.occupied[0].tolist() == [True, False]


# ----------------------------------------------------------------- round trip
def random_grid(seed: int, unknown_inside_occupied: bool) -> OccupancyGrid:
    rng = np.random.default_rng(seed)
    occ = rng.random((7, 11)) < 0.3
    unk = rng.random((7, 11)) < 0.2
    occ = occ | unk if unknown_inside_occupied else occ & ~unk
    return OccupancyGrid(occ, 0.037, (-1.2345678901234567, 3.3000000000000003), unk)


@pytest.mark.parametrize("image_name", [None, "other.pgm", "picture.png"])
def test_save_load_round_trip(tmp_path: Path, image_name: str | None) -> None:
    grid = random_grid(1, unknown_inside_occupied=True)
    ros.save(grid, tmp_path / "out.yaml", image_name)
    back = ros.load(tmp_path / "out.yaml")
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    np.testing.assert_array_equal(back.unknown, grid.unknown)
    assert back.resolution == grid.resolution
    assert back.origin == grid.origin


def test_round_trip_with_unknown_free(tmp_path: Path) -> None:
    grid = random_grid(2, unknown_inside_occupied=False)
    ros.save(grid, tmp_path / "out.yaml")
    back = ros.load(tmp_path / "out.yaml", unknown_free=True)
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    np.testing.assert_array_equal(back.unknown, grid.unknown)


def test_saved_files_follow_map_saver(tmp_path: Path) -> None:
    occ = np.array([[True, False, False], [False, False, True]])
    unk = np.array([[False, False, False], [False, True, True]])
    grid = OccupancyGrid(occ, 0.5, (1.0, -2.0), unk)
    ros.save(grid, tmp_path / "out.yaml")
    raw = (tmp_path / "out.pgm").read_bytes()
    assert raw.startswith(b"P5")
    with Image.open(tmp_path / "out.pgm") as im:
        assert im.size == (3, 2)
        px = np.asarray(im)
    # top image row = grid row 1: [free, unknown, unknown(wins over occupied)]
    assert px.tolist() == [[254, 205, 205], [0, 254, 254]]
    meta = yaml.safe_load((tmp_path / "out.yaml").read_text())
    assert meta["image"] == "out.pgm"
    assert meta["negate"] == 0
    assert meta["occupied_thresh"] == 0.65
    assert meta["free_thresh"] == 0.196
    assert meta["origin"] == [1.0, -2.0, 0.0]
    assert meta["resolution"] == 0.5


def test_save_without_unknown_mask(tmp_path: Path) -> None:
    grid = OccupancyGrid.from_ascii("#..\n..#")
    ros.save(grid, tmp_path / "g.yml")
    back = ros.load(tmp_path / "g.yml")
    np.testing.assert_array_equal(back.occupied, grid.occupied)
    assert not back.unknown.any()


@pytest.mark.parametrize(
    ("target", "image_name", "needle"),
    [
        ("out.yaml", "map.jpg", "image_name"),
        ("out.yaml", "../x.pgm", "image_name"),
        ("out.txt", None, "yaml_path"),
        ("missing/out.yaml", None, "does not exist"),
    ],
)
def test_save_rejects_bad_targets(
    tmp_path: Path, target: str, image_name: str | None, needle: str
) -> None:
    with pytest.raises(MapError, match=needle):
        ros.save(OccupancyGrid.from_ascii("#."), tmp_path / target, image_name)


# ----------------------------------------------------------------- malformed files
def test_invalid_yaml_syntax(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text("image: [unclosed\nresolution: 0.05\n")
    with pytest.raises(MapError, match="not valid YAML"):
        ros.load(path)


@pytest.mark.parametrize("text", ["", "- a\n- b\n", "just a string\n"])
def test_yaml_not_a_mapping(tmp_path: Path, text: str) -> None:
    path = tmp_path / "m.yaml"
    path.write_text(text)
    with pytest.raises(MapError, match="mapping"):
        ros.load(path)


@pytest.mark.parametrize("key", sorted(GOOD_YAML))
def test_missing_required_key(tmp_path: Path, key: str) -> None:
    write_pgm(tmp_path / "m.pgm", [[0]])
    with pytest.raises(MapError, match=rf"missing required key\(s\) {key};"):
        ros.load(write_yaml(tmp_path, **{key: None}))


@pytest.mark.parametrize(
    ("key", "value", "valid"),
    [
        ("image", "", "non-empty"),
        ("image", 3, "non-empty"),
        ("resolution", "abc", "> 0"),
        ("resolution", -0.05, "> 0"),
        ("resolution", 0, "> 0"),
        ("resolution", float("nan"), "> 0"),
        ("resolution", True, "> 0"),
        ("origin", [0.0, 0.0], "3 numbers"),
        ("origin", "0 0 0", "3 numbers"),
        ("origin", [0.0, float("nan"), 0.0], "finite"),
        ("origin", [0.0, "a", 0.0], "finite"),
        ("negate", 2, "0 or 1"),
        ("negate", "no way", "0 or 1"),
        ("occupied_thresh", 1.5, r"\[0, 1\]"),
        ("free_thresh", -0.1, r"\[0, 1\]"),
        ("free_thresh", "low", r"\[0, 1\]"),
        ("mode", "ternary", "trinary, scale, raw"),
    ],
)
def test_bad_values_name_key_value_and_valid_range(
    tmp_path: Path, key: str, value: object, valid: str
) -> None:
    write_pgm(tmp_path / "m.pgm", [[0]])
    with pytest.raises(MapError, match=valid) as info:
        ros.load(write_yaml(tmp_path, **{key: value}))
    assert key in str(info.value)
    assert repr(value) in str(info.value) or str(value) in str(info.value)


def test_free_thresh_must_be_below_occupied(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", [[0]])
    with pytest.raises(MapError, match="free_thresh.*smaller than occupied_thresh"):
        ros.load(write_yaml(tmp_path, free_thresh=0.65, occupied_thresh=0.65))


def test_missing_image_file(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="'image'.*nothere.pgm"):
        ros.load(write_yaml(tmp_path, image="nothere.pgm"))


def test_missing_yaml_file(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="nope.yaml"):
        ros.load(tmp_path / "nope.yaml")


def test_truncated_pgm(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"P5\n10 10\n255\n" + b"\x00" * 5)
    with pytest.raises(MapError, match="m.pgm"):
        ros.load(write_yaml(tmp_path))


def test_garbage_image(tmp_path: Path) -> None:
    (tmp_path / "m.pgm").write_bytes(b"this is not an image at all")
    with pytest.raises(MapError, match="cannot read image"):
        ros.load(write_yaml(tmp_path))


def test_huge_png_header_refused(tmp_path: Path) -> None:
    png_claiming(tmp_path / "m.png", 100_000, 100_000)
    with pytest.raises(MapError, match="too large|decodes at most"):
        ros.load(write_yaml(tmp_path, image="m.png"))


def test_size_limit_applies_before_decoding(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    write_pgm(tmp_path / "m.pgm", np.zeros((10, 10), dtype=np.uint8))

    def must_not_decode(*args: object) -> None:
        raise AssertionError("pixels were decoded")

    monkeypatch.setattr(image, "MAX_IMAGE_PIXELS", 99)
    monkeypatch.setattr(image, "_decode", must_not_decode)
    with pytest.raises(MapError, match="10 x 10"):
        ros.load(write_yaml(tmp_path))
    with pytest.raises(MapError, match="10 x 10"):
        image.load(tmp_path / "m.pgm", resolution=1.0)


# ----------------------------------------------------------------- image.load
def test_image_load_threshold_and_flip(tmp_path: Path) -> None:
    # threshold 0.5: v = 127 -> p = 128/255 > 0.5 obstacle; v = 128 -> 127/255 free
    path = write_pgm(tmp_path / "a.pgm", [[127, 128], [255, 0]])
    grid = image.load(path, resolution=0.25, origin=(1.0, 2.0))
    np.testing.assert_array_equal(grid.occupied, [[False, True], [True, False]])
    assert grid.resolution == 0.25
    assert grid.origin == (1.0, 2.0)
    assert grid.unknown is None
    neg = image.load(path, resolution=0.25, negate=True)
    np.testing.assert_array_equal(neg.occupied, [[True, False], [False, True]])
    strict = image.load(path, resolution=1.0, threshold=0.9)
    np.testing.assert_array_equal(strict.occupied, [[False, True], [False, False]])


def test_image_load_transparent_background_is_free(tmp_path: Path) -> None:
    rgba_png(tmp_path, [(0, 0, 0, 0), (0, 0, 0, 255), (255, 255, 255, 0)])
    grid = image.load(tmp_path / "m.png", resolution=1.0)
    assert grid.occupied[0].tolist() == [False, True, False]


@pytest.mark.parametrize(
    ("kwargs", "needle"),
    [
        ({"resolution": None}, "--resolution"),
        ({"resolution": -1.0}, "resolution"),
        ({"resolution": float("nan")}, "resolution"),
        ({"resolution": 1.0, "threshold": 1.5}, "threshold"),
        ({"resolution": 1.0, "origin": (0.0, float("inf"))}, "origin"),
    ],
)
def test_image_load_bad_arguments(tmp_path: Path, kwargs: dict, needle: str) -> None:
    path = write_pgm(tmp_path / "a.pgm", [[0]])
    with pytest.raises(MapError, match=needle):
        image.load(path, **kwargs)


# ----------------------------------------------------------------- maps.load dispatch
def test_maps_load_image_needs_resolution(tmp_path: Path) -> None:
    path = write_pgm(tmp_path / "a.pgm", [[0, 255]])
    with pytest.raises(MapError, match="--resolution"):
        maps.load(path)
    grid = maps.load(path, resolution=0.1, origin=(3.0, 4.0))
    assert grid.occupied.tolist() == [[True, False]]
    assert (grid.resolution, grid.origin) == (0.1, (3.0, 4.0))


def test_maps_load_yaml_rejects_resolution(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", [[0]])
    with pytest.raises(MapError, match="resolution"):
        maps.load(write_yaml(tmp_path), resolution=0.1)


def test_maps_load_suffix_case_and_unknown_free(tmp_path: Path) -> None:
    write_pgm(tmp_path / "m.pgm", [[0, 205, 254]])
    path = write_yaml(tmp_path, name="M.YAML")
    assert maps.load(path).occupied[0].tolist() == [True, True, False]
    free = maps.load(path, unknown_free=True)
    assert free.occupied[0].tolist() == [True, False, False]
    assert free.unknown[0].tolist() == [False, True, False]


def test_maps_load_movingai(tmp_path: Path) -> None:
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 2\nwidth 3\nmap\n@..\n..T\n")
    grid = maps.load(path)
    # file row 0 (top) is grid row 1
    np.testing.assert_array_equal(grid.occupied, [[False, False, True], [True, False, False]])
    assert (grid.resolution, grid.origin) == (1.0, (0.0, 0.0))
    scaled = maps.load(path, resolution=0.5, origin=(-1.0, 1.0))
    np.testing.assert_array_equal(scaled.occupied, grid.occupied)
    assert (scaled.resolution, scaled.origin) == (0.5, (-1.0, 1.0))


def test_maps_load_unknown_suffix(tmp_path: Path) -> None:
    path = tmp_path / "map.txt"
    path.write_text("hello")
    with pytest.raises(MapError, match="map.txt") as info:
        maps.load(path)
    for suffix in (".yaml", ".map", ".png", ".pgm"):
        assert suffix in str(info.value)


@pytest.mark.parametrize("name", ["gone.yaml", "gone.map", "gone.png"])
def test_maps_load_missing_file(tmp_path: Path, name: str) -> None:
    with pytest.raises(MapError, match=name) as info:
        maps.load(tmp_path / name, resolution=None if name.endswith("yaml") else 1.0)
    assert ".yaml" in str(info.value) and ".map" in str(info.value)


# ----------------------------------------------------------------- hostile paths and values
def one_line(info: pytest.ExceptionInfo[BaseException], limit: int = 300) -> str:
    msg = str(info.value)
    assert "\n" not in msg and len(msg) <= limit, msg
    return msg


LONG = "x" * 300  # one path component over the 255-byte limit of Linux file systems


@pytest.mark.parametrize("suffix", [".yaml", ".map", ".png"])
def test_path_component_over_255_bytes_is_a_map_error(tmp_path: Path, suffix: str) -> None:
    with pytest.raises(MapError, match="map file '.*xxx.*cannot be opened: File name too long"
                       ) as info:
        maps.load(tmp_path / (LONG + suffix), resolution=None if suffix == ".yaml" else 1.0)
    one_line(info)


def test_ros_image_name_over_255_bytes_names_the_key(tmp_path: Path) -> None:
    path = write_yaml(tmp_path, image=LONG + ".pgm")
    with pytest.raises(MapError, match="key 'image' names.*cannot be opened: File name too long"
                       ) as info:
        ros.load(path)
    one_line(info)
    with pytest.raises(MapError, match="NUL"):
        ros.load(write_yaml(tmp_path, image="a\0.pgm"))


def test_ros_yaml_path_over_255_bytes(tmp_path: Path) -> None:
    with pytest.raises(MapError, match="File name too long") as info:
        ros.load(tmp_path / (LONG + ".yaml"))
    one_line(info)


def test_image_resolution_that_would_give_an_infinite_extent_is_refused(tmp_path: Path) -> None:
    path = write_pgm(tmp_path / "m.pgm", [[0, 254]])
    with pytest.raises(ConfigError, match=r"resolution must be in .* m/cell, got 1e\+308") as info:
        image.load(path, resolution=1e308)
    one_line(info)
    with pytest.raises(ConfigError, match="resolution must be in"):
        maps.load(path, resolution=1e308)
    with pytest.raises(ConfigError, match="resolution must be in"):
        ros.load(write_yaml(tmp_path, resolution=1e308))
    assert image.load(path, resolution=1e6).extent[1] == 2e6


def test_ros_yaml_depth_and_alias_limits(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_text("image: " + "[" * 100 + "]" * 100 + "\n")
    with pytest.raises(MapError, match="nested deeper than 64 levels") as info:
        ros.load(path)
    one_line(info)
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 10)}]" for i in range(1, 10)]
    path.write_text("\n".join(lines) + "\n")  # 10^10 values once expanded
    with pytest.raises(MapError, match="more than 500,000 values once aliases are expanded"
                       ) as info:
        ros.load(path)
    one_line(info)


def test_ros_yaml_not_utf8(tmp_path: Path) -> None:
    path = tmp_path / "m.yaml"
    path.write_bytes(b"image: m.pgm\nresolution: 0.05 # \xff\xfe\n")
    with pytest.raises(MapError, match=r"m.yaml.*byte 32 is not valid UTF-8") as info:
        ros.load(path)
    one_line(info)


@pytest.mark.parametrize(
    ("field", "text", "match"),
    [
        (4, "1_0", r"start_x must be an integer, got '1_0'"),  # int() would read 10
        (5, "+1", r"start_y must be an integer, got '\+1'"),
        (6, " 1", r"goal_x must be an integer, got ' 1'"),
        (2, "9" * 19, r"width must be an integer, got '9{19}' \(plain digits 0-9, at most 18\)"),
        (8, "1_0.5", r"optimal_length must be a decimal number >= 0, got '1_0.5'"),
        (8, "inf", r"optimal_length must be a decimal number"),
        (8, "-1.5", r"optimal_length must be a decimal number >= 0"),
        (8, "1e999", r"optimal_length must be a decimal number"),
    ],
)
def test_movingai_scen_fields_are_parsed_strictly(
    tmp_path: Path, field: int, text: str, match: str
) -> None:
    fields = ["0", "m.map", "12", "12", "1", "1", "2", "1", "1.0"]
    fields[field] = text
    path = tmp_path / "m.map.scen"
    path.write_text("version 1\n" + "\t".join(fields) + "\n")
    with pytest.raises(MapError, match="line 2: " + match) as info:
        movingai.load_scenarios(path)
    one_line(info)
    fields[field] = {8: "1.5e0"}.get(field, "10")
    path.write_text("version 1\n" + "\t".join(fields) + "\n")
    (problem,) = movingai.load_scenarios(path)
    assert problem.optimal_length == (1.5 if field == 8 else 1.0)


def test_movingai_header_digits_are_bounded(tmp_path: Path) -> None:
    path = tmp_path / "m.map"
    path.write_text("type octile\nheight " + "9" * 5000 + "\nwidth 2\nmap\n")
    with pytest.raises(MapError, match="line 2 must be 'height <positive int>'") as info:
        movingai.load_map(path)
    one_line(info)


def test_save_to_a_folder_name_over_255_bytes(tmp_path: Path) -> None:
    target = tmp_path / LONG / "m.yaml"
    with pytest.raises(MapError, match="folder '.*xxx' cannot be used: File name too long"
                       ) as info:
        ros.save(OccupancyGrid.from_ascii("#."), target)
    one_line(info)
    with pytest.raises(MapError, match="cannot write map .*File name too long") as info:
        ros.save(OccupancyGrid.from_ascii("#."), tmp_path / (LONG + ".yaml"))
    one_line(info)


def test_movingai_origin_must_be_a_pair(tmp_path: Path) -> None:
    path = tmp_path / "tiny.map"
    path.write_text("type octile\nheight 1\nwidth 2\nmap\n@.\n")
    with pytest.raises(MapError, match="origin must be two numbers"):
        maps.load(path, origin=3.0)  # type: ignore[arg-type]
