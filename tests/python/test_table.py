"""The Python package against the C++ library: shapes, round trips, errors."""
import json

import numpy as np
import pytest

import skinspace

# Issue 15: forward(invert(rgb)) gives rgb back, relative RGB closure median <= 1e-3 on
# 1000 typical tones.
ROUND_TRIP_MEDIAN = 1e-3


def test_table_basics(table):
    w = table.wavelengths_nm
    assert w.ndim == 1 and w[0] == pytest.approx(380) and w[-1] == pytest.approx(1000)
    info = table.info()
    assert isinstance(info, dict) and info, "info() is the table summary as a dict"
    assert json.dumps(info)
    assert "cache" in skinspace.inverse_methods()


def test_forward_shapes_and_occlusion(table, typical_tones):
    p = typical_tones[:10]
    c = table.forward(p)
    for k in ("xyz", "lab", "rgb_linear"):
        assert c[k].shape == (10, 3)
    half = table.forward(p, occlusion=0.5)
    np.testing.assert_allclose(half["rgb_linear"], 0.5 * c["rgb_linear"], rtol=1e-12)
    s = table.spectrum(p)
    assert s.shape == (10, table.wavelengths_nm.size) and s.dtype == np.float32
    assert np.all((s > 0) & (s < 1))
    np.testing.assert_allclose(table.spectrum(p, occlusion=np.full(10, 0.25)), 0.25 * s, rtol=1e-6)


@pytest.mark.parametrize("method", ["cache", "flann"])
def test_invert_round_trips(table, typical_tones, method):
    rgb = table.forward(typical_tones)["rgb_linear"]
    r = table.invert(rgb, method=method)
    assert r["params"].shape == (1000, 5) and r["uncertainty"].shape == (1000, 6)
    back = table.forward(r["params"], r["occlusion"])["rgb_linear"]
    rel = np.abs(back - rgb).max(axis=1) / rgb.max(axis=1)
    print(f"{method}: relative RGB closure median {np.median(rel):.2e}, p99 {np.quantile(rel, 0.99):.2e}")
    assert np.median(rel) <= ROUND_TRIP_MEDIAN
    assert r["in_gamut"].mean() > 0.99


def test_invert_flags_bad_colours_and_refuses_bad_arguments(table):
    bad = np.array([[np.nan, 0.2, 0.1], [0, 0, 0], [-0.1, 0.2, 0.2], [1e6, 1e6, 1e6]], dtype=np.float32)
    r = table.invert(bad, method="flann")
    assert not r["in_gamut"].any()
    assert np.isfinite(r["params"]).all()
    with pytest.raises(ValueError, match="not one of: cache, flann, mlp"):
        table.invert(bad, method="hsv")
    with pytest.raises(ValueError, match=r"shape \(N, 3\)"):
        table.invert(np.zeros((4, 2)))
    with pytest.raises(ValueError, match="outside \\[0, 1\\]"):
        table.forward(np.array([[0.05, 0.7, 0.02, 0.75, 100]]), occlusion=2.0)
    with pytest.raises(RuntimeError, match="does not exist"):
        skinspace.Table("/nonexistent/table.h5")


def test_color_of_a_grey_reflector():
    w = np.arange(380, 781, 5, dtype=float)
    c = skinspace.color(w, np.full((2, w.size), 0.5))
    np.testing.assert_allclose(c["xyz"][:, 1], 0.5, rtol=1e-9)
    np.testing.assert_allclose(c["rgb_linear"], 0.5, atol=2e-4)  # the D65 white's few 1e-4 (srgb.h)


def test_mlp_npz_export_reproduces_the_encoder(table, typical_tones, tmp_path):
    path = skinspace.export_mlp_npz(str(tmp_path / "mlp.npz"), table=table)
    w = dict(np.load(path))
    assert "formulas" in w
    rgb = table.forward(typical_tones[:200])["rgb_linear"]
    params, occlusion = skinspace.mlp_encode(w, rgb)
    r = table.invert(rgb, method="mlp")
    # The C++ encoder runs in float (fast exp): 1e-4 relative.
    np.testing.assert_allclose(params, r["params"], rtol=1e-4, atol=1e-7)
    np.testing.assert_allclose(occlusion, r["occlusion"], rtol=1e-4)
    # The decoder reproduces the table's spectra within its measured accuracy (lut/README:
    # spectral RMS median 0.00088).
    _, spectra = skinspace.mlp_decode(w, typical_tones[:200])
    rms = np.sqrt(((spectra - table.spectrum(typical_tones[:200])) ** 2).mean(axis=1))
    assert np.median(rms) < 0.005


def test_image_round_trip(table, cli, tmp_path):
    r = cli("demo", "--size", "16", "--method", "flann", "-q", "-o", str(tmp_path / "demo"))
    assert r.returncode == 0, r.stderr
    albedo, maps, back = (str(tmp_path / f) for f in ("demo/albedo.exr", "maps.exr", "back.exr"))
    s = skinspace.invert_image(albedo, maps, table=table, method="flann")
    assert s["inverted"] == 256 and s["in_gamut"] >= 250
    skinspace.reconstruct(maps, back, table=table, bands=[850.0])
    with pytest.raises(RuntimeError):
        skinspace.invert_image(str(tmp_path / "missing.exr"), maps, table=table)
    # An output that is the input is refused before any work, through the library too.
    before = open(albedo, "rb").read()
    with pytest.raises(RuntimeError, match="is the same file as input"):
        skinspace.invert_image(albedo, albedo, table=table, method="flann")
    with pytest.raises(RuntimeError, match="is the same file as input"):
        skinspace.reconstruct(maps, maps, table=table)
    assert open(albedo, "rb").read() == before
