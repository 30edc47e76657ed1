"""skinspace: biophysical skin parameters <-> RGB albedo <-> spectral reflectance (380-1000 nm).

    import numpy as np, skinspace
    t = skinspace.Table()                                   # the shipped default table
    c = t.forward(np.array([[0.05, 0.7, 0.02, 0.75, 100]]))  # xyz, lab, rgb_linear (N, 3)
    r = t.invert(c["rgb_linear"], method="cache")            # params (N, 5), occlusion, ...
    R = t.spectrum(r["params"], r["occlusion"])              # (N, W) on t.wavelengths_nm

Parameters (columns of `params`): melanin, eumelanin_ratio, blood, oxygenation, thickness_um;
occlusion o in (0, 1] with rgb = o * albedo(params). Colours are linear Rec.709 (D65).
Errors raise ValueError (bad arguments) or RuntimeError (files), with the CLI's messages.
"""
import json as _json

from ._skinspace import (Table, __version__, color, data_dir, default_table_path, inverse_methods,
                         mlp_arrays)
from .mlp_export import export_mlp_npz, mlp_decode, mlp_encode

PARAM_NAMES = ("melanin", "eumelanin_ratio", "blood", "oxygenation", "thickness_um")


def _info(self):
    """The table's provenance, grid, ranges and integrity, as `skinspace info --json`."""
    return _json.loads(self._info_json())


Table.info = _info


def _table(table):
    return table if isinstance(table, Table) else Table(table)


def invert_image(input, output, table=None, **options):
    """Inverts an image file into a maps EXR (see Table.invert_image); `table`: a Table or a path."""
    return _table(table).invert_image(input, output, **options)


def reconstruct(maps, output, table=None, **options):
    """A maps EXR -> albedo EXR (see Table.reconstruct); `table`: a Table or a path."""
    return _table(table).reconstruct(maps, output, **options)


__all__ = ["Table", "color", "invert_image", "reconstruct", "export_mlp_npz", "mlp_encode", "mlp_decode",
           "mlp_arrays", "data_dir", "default_table_path", "inverse_methods", "PARAM_NAMES", "__version__"]
