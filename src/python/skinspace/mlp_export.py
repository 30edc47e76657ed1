"""The compact MLP without C++: its weights as a NumPy .npz file, and a NumPy reference of
the encoder (RGB -> parameters, occlusion) and decoder (parameters -> RGB, spectrum).

The networks (lut/README.md "MLP"): dense layers y = W a + b, tanh on every hidden layer,
linear output.
  encoder  x = ((w, c1, c2) - in_mean) / in_scale with w = mean(ln rgb), c1 = ln r - ln g,
           c2 = ln g - ln b (channels floored at 1e-6); z = net(x); v = out_lo + sigmoid(z) *
           (out_hi - out_lo), clamped to [box_lo, box_hi]: five warped parameters u, then ln o.
  decoder  x = 2 (u - box_lo[:5]) / (box_hi[:5] - box_lo[:5]) - 1 (clamped to [-1, 1]);
           y = net(x) * dec_scale + dec_mean: ln rgb of the albedo (3), then C PCA coefficients;
           R = exp(mean_ln_r + coef @ basis) on wavelengths_nm.
  warps    value = u (0 linear), u^2 (1 sqrt), u^3 (2 cbrt), u^4 (3 quartic root).
"""
import numpy as np

from . import _skinspace

_POWER = {0: 1, 1: 2, 2: 3, 3: 4}


def export_mlp_npz(output, weights=None, table=None):
    """Writes the MLP weights file `weights` (default: the shipped one) as a .npz at `output`."""
    arrays = _skinspace.mlp_arrays(weights, table)
    out = {k: (np.asarray(v) if not isinstance(v, str) else np.array(v)) for k, v in arrays.items()}
    out["formulas"] = np.array(__doc__)
    np.savez(output, **out)
    return output


def _layers(w, prefix):
    n = sum(1 for k in w if k.startswith(prefix + "_W"))
    return [(np.asarray(w[f"{prefix}_W{l}"], dtype=np.float64), np.asarray(w[f"{prefix}_b{l}"], dtype=np.float64))
            for l in range(n)]


def _run(layers, x):
    a = x
    for i, (W, b) in enumerate(layers):
        a = a @ W.T + b
        if i + 1 < len(layers):
            a = np.tanh(a)
    return a


def _unwarp(w, u):
    power = np.array([_POWER[int(k)] for k in w["warp"]], dtype=np.float64)
    return u ** power


def mlp_encode(w, rgb_linear):
    """NumPy encoder: (N, 3) linear Rec.709 -> (params (N, 5) natural units, occlusion (N,))."""
    rgb = np.maximum(np.asarray(rgb_linear, dtype=np.float64), 1e-6)
    l = np.log(rgb)
    f = np.stack([l.mean(axis=1), l[:, 0] - l[:, 1], l[:, 1] - l[:, 2]], axis=1)
    z = _run(_layers(w, "encoder"), (f - w["in_mean"]) / w["in_scale"])
    v = w["out_lo"] + (w["out_hi"] - w["out_lo"]) / (1 + np.exp(-z))
    v = np.clip(v, w["box_lo"], w["box_hi"])
    return _unwarp(w, v[:, :5]), np.exp(v[:, 5])


def mlp_decode(w, params):
    """NumPy decoder: params (N, 5) natural units -> (rgb_linear (N, 3) albedo, spectra (N, W))."""
    p = np.asarray(params, dtype=np.float64)
    power = np.array([_POWER[int(k)] for k in w["warp"]], dtype=np.float64)
    u = p ** (1.0 / power)
    lo, hi = w["box_lo"][:5], w["box_hi"][:5]
    x = np.clip((u - lo) / (hi - lo), 0, 1) * 2 - 1
    y = _run(_layers(w, "decoder"), x) * w["dec_scale"] + w["dec_mean"]
    spectra = np.exp(w["mean_ln_r"] + y[:, 3:] @ np.asarray(w["basis"], dtype=np.float64))
    return np.exp(y[:, :3]), spectra
