"""Uniform records: one layout packs them and gives the offsets the kernels read."""

import numpy as np
import pytest

from softgl.shaders import terrain, water
from softgl.shaders.layout import Layout


def test_a_layout_packs_each_field_at_its_offset():
    lay = Layout("demo", ("eye", 3), ("k", 1), ("m", 4))
    assert (lay.at("eye"), lay.at("k"), lay.at("m"), lay.size) == (0, 3, 4, 8)
    a = lay.pack(m=np.arange(4.0).reshape(2, 2), k=0.1, eye=(1, 2, 3))
    assert a.dtype == np.float32
    np.testing.assert_array_equal(a, np.float32([1, 2, 3, 0.1, 0, 1, 2, 3]))


@pytest.mark.parametrize("values, match", [
    (dict(eye=(1, 2, 3)), "no value for k"),
    (dict(eye=(1, 2, 3), k=1, kk=2), "no field kk"),
    (dict(eye=(1, 2), k=1), "eye must have 3 values, got 2"),
    (dict(eye=(1, 2, 3), k=(1, 2)), "k must have 1 value, got 2"),
    (dict(eye=(1, np.nan, 3), k=1), "expected finite"),
])
def test_a_record_that_does_not_fit_is_refused(values, match):
    with pytest.raises(ValueError, match=match):
        Layout("demo", ("eye", 3), ("k", 1)).pack(**values)


def test_every_parameter_of_a_fragment_stage_has_its_field():
    # the scene's parameter records against the layouts that carry them to the kernels
    # (the waves go to the wave table, not to these uniforms)
    assert set(terrain.TerrainShading._fields) <= set(dict(terrain.UNIFORMS.fields))
    assert set(water.WaterParams._fields) - {"waves", "amplitudes"} <= set(dict(water.UNIFORMS.fields))


def test_the_kernels_offsets_are_the_layouts():
    for mod, names in ((water, {"_U_EYE": "eye", "_U_SKY": "sky_on", "_U_VP": "view_proj",
                                 "_U_MVP": "mirror_view_proj", "_U_LOOK": "lookup_distance"}),
                       (terrain, {"_U_EYE": "eye", "_U_TILING": "normal_tiling",
                                  "_U_FOGD": "fog_density"})):
        for const, field in names.items():
            assert getattr(mod, const) == mod.UNIFORMS.at(field)
    s = terrain.TerrainShading()
    u = terrain.uniform_array(s, (0.5, 1.5, 2.5))
    assert tuple(u[terrain._U_LPOS:terrain._U_LPOS + 3]) == tuple(np.float32(s.light_position))
    assert u[terrain._U_TILING] == np.float32(s.normal_tiling)
