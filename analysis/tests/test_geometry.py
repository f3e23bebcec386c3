"""Spine distances, Lees-Edwards images and contacts against brute force."""
import numpy as np
import pytest

from sphero_analysis import geometry


def brute_distance(ci, ui, Ai, cj, uj, Aj, n=1501):
    s = np.linspace(-Ai, Ai, n)[:, None]
    t = np.linspace(-Aj, Aj, n)[:, None]
    P = ci + s * ui
    Q = cj + t * uj
    d = np.hypot(P[:, None, 0] - Q[None, :, 0], P[:, None, 1] - Q[None, :, 1])
    return d.min()


def test_distance_matches_dense_sampling():
    rng = np.random.default_rng(4)
    for _ in range(40):
        ci, cj = rng.uniform(-2, 2, 2), rng.uniform(-2, 2, 2)
        a, b = rng.uniform(0, np.pi, 2)
        ui, uj = np.array([np.cos(a), np.sin(a)]), np.array([np.cos(b), np.sin(b)])
        Ai, Aj = rng.uniform(0, 2, 2)
        r, Pi, Pj, crossed = geometry.spine_distance(ci, ui, Ai, cj, uj, Aj)
        ref = brute_distance(ci, ui, Ai, cj, uj, Aj)
        # Sampling overestimates by at most half a step times sqrt(2).
        assert ref - 0.003 <= r <= ref + 1e-12
        assert r == pytest.approx(np.hypot(*(Pi - Pj)), abs=1e-12)
        if crossed:
            assert r == 0


def test_crossing_and_parallel_cases():
    x, y = np.array([1.0, 0]), np.array([0, 1.0])
    r, *_, crossed = geometry.spine_distance([0, 0], x, 1, [0.2, 0], y, 1)  # an X
    assert crossed and r == 0
    r, *_, crossed = geometry.spine_distance([0, 0], x, 1, [0, 0.3], x, 1)  # parallel
    assert not crossed and r == pytest.approx(0.3)
    r, *_, crossed = geometry.spine_distance([0, 0], x, 1, [1.5, 0], x, 1)  # collinear overlap
    assert crossed and r == 0
    r, *_, crossed = geometry.spine_distance([0, 0], x, 1, [3.0, 0], x, 0.5)  # collinear apart
    assert not crossed and r == pytest.approx(1.5)
    r, *_ = geometry.spine_distance([0, 0], x, 0, [0.6, 0.8], y, 0)  # disks
    assert r == pytest.approx(1.0)


def test_nearest_image_finds_every_image_closer_than_half_a_box():
    """The rule is exact for separations below L/2 (what the model's box-size check ensures):
    such an image lies in the row the rule picks and in the column it reduces to."""
    rng = np.random.default_rng(5)
    L, gamma = 10.0, 0.37
    checked = 0
    for _ in range(2000):
        dx, dy = rng.uniform(-2 * L, 2 * L, 2)
        ex, ey = geometry.nearest_image(dx, dy, L, gamma)
        images = [(dx - k * gamma * L - m * L, dy - k * L)
                  for k in range(-3, 4) for m in range(-4, 5)]
        best = min(np.hypot(*im) for im in images)
        assert abs(ey) <= L / 2 and abs(ex) <= L / 2
        assert min(np.hypot(ex - a, ey - b) for a, b in images) < 1e-9  # it is an image
        if best < L / 2:
            checked += 1
            assert np.hypot(ex, ey) == pytest.approx(best)
    assert checked > 100


def test_contacts_across_the_lees_edwards_boundary():
    L, gamma = 20.0, 0.25
    # Particle 1 sits just below the top; its image one box down (x - gamma L) touches particle 0.
    conf = {"L": L, "gamma": gamma, "x": np.array([5.0, 5.0 + gamma * L + 0.2]),
            "y": np.array([-L / 2 + 0.3, L / 2 - 0.4]), "theta": np.array([0.0, 0.0]),
            "R": np.array([0.5, 0.7]), "A": np.array([1.0, 1.4]),
            }
    c = geometry.contacts(conf)
    assert list(c["i"]) == [0] and list(c["j"]) == [1]
    r = 0.7
    assert c["r"][0] == pytest.approx(r)
    d = 1.2
    assert c["magnitude"][0] == pytest.approx((1 / d) * (1 - r / d))
    np.testing.assert_allclose(c["n"][0], [0, 1])  # from j (below, as image) to i
    np.testing.assert_allclose(c["shift"][0], [-gamma * L, -L])
    np.testing.assert_array_equal(geometry.contact_numbers(conf, c), [1, 1])
    conf["y"][1] -= 0.6  # apart
    assert geometry.contacts(conf)["i"].size == 0


def test_outline_is_to_scale():
    poly = geometry.outline(1.0, 2.0, np.pi / 2, 0.5, 2.0)
    assert poly[:, 1].max() == pytest.approx(2.0 + 2.5) and poly[:, 1].min() == pytest.approx(-0.5)
    assert poly[:, 0].max() == pytest.approx(1.5, abs=1e-3)
    # Shoelace area against R^2 (pi + 4 alpha) (polygon slightly smaller).
    x, y = poly[:, 0], poly[:, 1]
    area = 0.5 * abs(np.dot(x, np.roll(y, 1)) - np.dot(y, np.roll(x, 1)))
    assert area == pytest.approx(0.25 * (np.pi + 16), rel=2e-3)
