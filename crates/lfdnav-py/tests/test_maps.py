"""Maps, map sets (embedded and from folders), A*, and their errors."""
import math
import pickle

import numpy as np
import pytest

import lfdnav
from conftest import MAPS


def test_from_numpy_round_trip_and_shape():
    a = np.zeros((4, 6), dtype=bool)
    a[1, 2] = a[3, 5] = True
    m = lfdnav.Map.from_numpy(a)
    assert m.shape == (4, 6) and (m.width, m.height) == (6, 4)
    assert m.to_numpy().dtype == np.bool_
    np.testing.assert_array_equal(m.to_numpy(), a)
    assert m.is_blocked(2, 1) and not m.is_blocked(1, 2)
    assert m.is_blocked(-1, 0), "outside the map counts as obstacle"
    assert m.blocked_count() == 2
    assert lfdnav.Map.from_numpy(a.astype(np.uint8) * 7) == m, "nonzero = obstacle"


@pytest.mark.parametrize("bad, exc", [(np.zeros(5), ValueError), (np.zeros((0, 3)), ValueError),
                                      (np.array([["a", "b"]]), TypeError)])
def test_from_numpy_rejects(bad, exc):
    with pytest.raises(exc):
        lfdnav.Map.from_numpy(bad)


def test_from_numpy_checks_the_cell_limit_before_copying():
    # A read-only view of one byte: 10,001 x 10,000 cells cost nothing until copied, and the
    # copy is what the limit (docs/limits.md: 10^8 cells) must prevent.
    for shape in [(10_001, 10_000), (100_000, 100_000)]:
        huge = np.broadcast_to(np.uint8(0), shape)
        with pytest.raises(ValueError, match="too large: at most 100000000 cells"):
            lfdnav.Map.from_numpy(huge)


def test_png_and_movingai_round_trip(tmp_path):
    m = lfdnav.Map.generate("medium", 5)
    for name in ("m.png", "m.map"):
        m.save(str(tmp_path / name))
    assert lfdnav.Map.from_png(str(tmp_path / "m.png")) == m
    assert lfdnav.Map.from_movingai(str(tmp_path / "m.map")) == m
    assert lfdnav.Map.load(str(tmp_path / "m.map")) == m


def test_generate_is_seeded():
    a, b, c = lfdnav.Map.generate("hard", 7), lfdnav.Map.generate("hard", 7), lfdnav.Map.generate("hard", 8)
    assert a == b and a != c
    assert a.shape == (53, 53)
    assert lfdnav.Map.generate("empty").blocked_count() == 0
    with pytest.raises(ValueError, match="unknown map category"):
        lfdnav.Map.generate("volcano")


def test_map_pickles():
    m = lfdnav.Map.generate("easy", 1)
    assert pickle.loads(pickle.dumps(m)) == m


def test_astar_known_answers():
    m = lfdnav.Map(10, 10)
    cells, length = lfdnav.astar(m, (0, 0), (9, 9))
    assert cells[0] == (0, 0) and cells[-1] == (9, 9) and len(cells) == 10
    assert length == pytest.approx(9 * math.sqrt(2))
    _, length = lfdnav.astar(m, (0, 0), (9, 4))
    assert length == pytest.approx(5 + 4 * math.sqrt(2)), "octile distance on an open map"
    a = np.zeros((5, 5), dtype=bool)
    a[:, 2] = True  # a wall cuts the map in two
    assert lfdnav.astar(lfdnav.Map.from_numpy(a), (0, 0), (4, 4)) is None


def test_astar_errors():
    m = lfdnav.Map(5, 5)
    with pytest.raises(lfdnav.OutOfBoundsError, match=r"\(7, 0\) is outside the 5x5 map"):
        lfdnav.astar(m, (0, 0), (7, 0))
    a = np.zeros((5, 5), dtype=bool)
    a[0, 0] = True
    with pytest.raises(ValueError, match="obstacle"):
        lfdnav.astar(lfdnav.Map.from_numpy(a), (0, 0), (4, 4))


def test_missing_and_malformed_files(tmp_path):
    with pytest.raises(FileNotFoundError):
        lfdnav.Map.from_png(str(tmp_path / "nope.png"))
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n..\n")
    with pytest.raises(lfdnav.MapFormatError, match="bad.map"):
        lfdnav.Map.from_movingai(str(bad))
    with pytest.raises(FileNotFoundError):
        lfdnav.MapSet.load(str(tmp_path / "no_such_folder"))
    assert issubclass(lfdnav.MapFormatError, ValueError)
    # A map file where a map set's folder belongs is named as a file.
    lfdnav.Map(4, 4).save(str(tmp_path / "m.png"))
    with pytest.raises(NotADirectoryError, match="a file, not a folder"):
        lfdnav.MapSet.load(str(tmp_path / "m.png"))


def test_a_missing_file_says_its_cause_once(tmp_path):
    for load in (lambda: lfdnav.Map.from_png(str(tmp_path / "nope.png")),
                 lambda: lfdnav.load_model(str(tmp_path / "nope.json")),
                 lambda: lfdnav.MapSet.load(str(tmp_path / "no_such_folder"))):
        with pytest.raises(FileNotFoundError) as e:
            load()
        message = str(e.value)
        assert message.count("No such file or directory") + message.count("no such folder") == 1, message


def test_embedded_sets_equal_the_repository_folders():
    for embedded, folder in [(lfdnav.validation_maps(), MAPS / "validation"),
                             (lfdnav.training_maps(), MAPS / "train")]:
        loaded = lfdnav.MapSet.load(str(folder))
        assert embedded.map_names == loaded.map_names
        assert embedded.routes == loaded.routes
        for name in embedded.map_names[:: max(1, len(embedded.map_names) // 7)]:
            assert embedded.map(name) == loaded.map(name)


def test_validation_set_is_the_papers():
    v = lfdnav.validation_maps()
    assert (len(v.map_names), len(v)) == (40, 80)
    assert {(r[1], r[2]) for r in v.routes} == {((2, 2), (48, 48)), ((49, 2), (3, 50))}


def test_custom_routes_are_validated():
    m = lfdnav.Map(8, 8)
    s = lfdnav.MapSet.from_maps([("open", m)], [("open", (0, 0), (7, 7))])
    assert len(s) == 1 and s.routes == [("open", (0, 0), (7, 7))]
    with pytest.raises(lfdnav.MapFormatError, match="outside"):
        lfdnav.MapSet.from_maps([("open", m)], [("open", (0, 0), (8, 7))])
    with pytest.raises(ValueError, match="unknown map"):
        lfdnav.MapSet.from_maps([("open", m)], [("other", (0, 0), (7, 7))])
