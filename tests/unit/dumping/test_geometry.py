"""Geometry builders of the dumping simulation (truck body, dipper, door law, mesh import)."""

import math

import numpy as np
import pytest

from hislo.dumping import geometry as g
from hislo.errors import DataFileError, InputError
from hislo.scenario import default_scenario


@pytest.fixture(scope="module")
def scen():
    return default_scenario()


def test_body_dimensions_match_the_truck(scen):
    body = g.truck_body_mesh(scen.truck)
    v = body.vertices_m
    floor = v[np.unique(body.faces[body.parts["floor"]])]
    # inside width 6.5 m (Table 5.1 item 13), floor length from the catalogue
    assert np.ptp(floor[:, 1]) == pytest.approx(6.5)
    assert np.ptp(floor[:, 0]) == pytest.approx(scen.truck.body_inside_length_m)
    # lowest floor point at z = 0, rises to the tail by L tan(slope)
    assert floor[:, 2].min() == pytest.approx(0.0, abs=1e-12)
    assert floor[:, 2].max() == pytest.approx(
        scen.truck.body_inside_length_m * math.tan(scen.truck.floor_slope_rad))
    sides = v[np.unique(body.faces[body.parts["sides"]])]
    assert sides[:, 2].max() == pytest.approx(scen.truck.body_depth_m)  # rim at z = C
    assert set(body.parts) == {"floor", "front", "sides", "tail"}
    # every face in exactly one part
    ids = np.concatenate(list(body.parts.values()))
    assert np.array_equal(np.sort(ids), np.arange(len(body.faces)))


def test_flat_and_v_floors(scen):
    flat = g.truck_body_mesh(scen.truck.model_copy(update={"floor_shape": "flat"}))
    fl = flat.vertices_m[np.unique(flat.faces[flat.parts["floor"]])]
    assert np.allclose(fl[:, 2], 0.0)
    vee = g.truck_body_mesh(scen.truck.model_copy(update={"floor_shape": "v"}))
    fv = vee.vertices_m[np.unique(vee.faces[vee.parts["floor"]])]
    assert fv[:, 2].max() == pytest.approx(3.25 * math.tan(scen.truck.floor_slope_rad))


def test_dipper_door_tip_at_dump_height(scen):
    d = g.dipper_mesh(scen.shovel, dump_height_m=5.5, centre_xy_m=(1.0, 0.2))
    assert d.door_tip_closed_m[2] == pytest.approx(5.5)
    assert d.hinge_point_m[1] - d.door_tip_closed_m[1] == pytest.approx(scen.shovel.door_length_m)
    lo, hi = d.inside_lo_m, d.inside_hi_m
    assert hi - lo == pytest.approx([scen.shovel.dipper_width_m, scen.shovel.dipper_length_m,
                                     scen.shovel.dipper_height_m])


def test_door_law_endpoints_and_rotation(scen):
    sh = scen.shovel
    t = np.array([-1.0, 0.0, sh.door_opening_time_s / 2, sh.door_opening_time_s, 9.0])
    for law in ("cosine", "linear"):
        th = g.door_angle_rad(sh, t, law=law)
        assert th[0] == th[1] == pytest.approx(sh.door_closed_angle_rad)
        assert th[-1] == th[-2] == pytest.approx(sh.door_open_angle_rad)
        assert th[2] == pytest.approx(0.5 * (sh.door_closed_angle_rad + sh.door_open_angle_rad))
    with pytest.raises(InputError):
        g.door_angle_rad(sh, t, law="jerky")
    d = g.dipper_mesh(sh, dump_height_m=7.33)
    tip = g.rotate_about_axis(d.door_tip_closed_m[None], d.hinge_axis, d.hinge_point_m,
                              sh.door_open_angle_rad)[0]
    # opening moves the tip down by L sin(theta_open) (the clearance model's door drop)
    assert d.door_tip_closed_m[2] - tip[2] == pytest.approx(sh.door_drop_m())


def test_mesh_roundtrip_and_part_classification(scen, tmp_path):
    body = g.truck_body_mesh(scen.truck)
    for ext in ("stl", "obj"):
        path = body.save(tmp_path / f"body.{ext}")
        back = g.load_user_mesh(path)
        assert len(back.faces) == len(body.faces)
        for part in ("floor", "front"):
            assert len(back.parts[part]) == len(body.parts[part])
        # the tail's end plates are vertical: the classifier puts them with the sides
        assert len(back.parts["sides"]) + len(back.parts["tail"]) == \
            len(body.parts["sides"]) + len(body.parts["tail"])
    mm = g.load_user_mesh(tmp_path / "body.stl", scale_to_m=1e-3, parts="single")
    assert np.ptp(mm.vertices_m[:, 1]) == pytest.approx(6.5e-3)
    with pytest.raises(DataFileError):
        g.load_user_mesh(tmp_path / "missing.stl")


def test_side_view_png(scen, tmp_path):
    body = g.truck_body_mesh(scen.truck)
    d = g.dipper_mesh(scen.shovel, dump_height_m=7.33)
    out = g.plot_side_view(tmp_path / "v.png", body, d, door_rotation_rad=0.5,
                           positions_m=np.zeros((3, 3)), radii_m=np.full(3, 0.1),
                           dump_height_m=7.33)
    assert out.stat().st_size > 10_000
