"""Loading: properties, located errors as `DescriptionError`, warnings as Python
warnings, and the load options."""

import warnings

import numpy as np
import pytest

import sdem
from conftest import EXAMPLES

URDF = """<robot name="one">
  <link name="base"/>
  <link name="arm">
    <inertial>
      <mass value="{mass}"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>
    </inertial>
  </link>
  <joint name="j1" type="revolute">
    <parent link="base"/>
    <child link="arm"/>
    <axis xyz="0 0 1"/>
    <dynamics damping="0.5" friction="0.25"/>
    <limit effort="1" velocity="1" lower="-1" upper="1"/>
  </joint>
</robot>
"""


TIP = """  <link name="tip"/>
  <joint name="j2" type="revolute">
    <parent link="arm"/>
    <child link="tip"/>
    <axis xyz="0 1 0"/>
    <limit effort="1" velocity="1" lower="-1" upper="1"/>
  </joint>
</robot>
"""


def write(tmp_path, name, mass="1.0", massless_tip=False):
    path = tmp_path / name
    text = URDF.format(mass=mass)
    if massless_tip:
        text = text.replace("</robot>\n", TIP)
    path.write_text(text)
    return path


def test_properties():
    robot = sdem.load(EXAMPLES / "arm7.urdf")
    assert robot.dof == 7
    assert len(robot.joint_names) == 7
    assert robot.frames and all(isinstance(f, str) for f in robot.frames)
    assert robot.name == "arm7"
    assert "arm7" in repr(robot)


def test_an_invalid_file_raises_the_rendered_diagnostic(tmp_path):
    path = write(tmp_path, "bad.urdf", mass="-1.0")
    with pytest.raises(sdem.DescriptionError) as info:
        sdem.load(path)
    text = str(info.value)
    assert "link `arm` has negative mass" in text
    assert f"{path}:5:" in text  # file and line of the field
    assert '<mass value="-1.0"/>' in text  # the offending field, quoted
    assert "a mass must be zero or positive" in text
    assert isinstance(info.value, ValueError)


def test_a_missing_file_is_a_description_error(tmp_path):
    with pytest.raises(sdem.DescriptionError, match="cannot read"):
        sdem.load(tmp_path / "missing.urdf")


def test_warnings_are_python_warnings(tmp_path):
    path = write(tmp_path, "warn.urdf", massless_tip=True)
    with pytest.warns(sdem.DescriptionWarning, match="joint `j2` moves only massless") as record:
        robot = sdem.load(path)
    line = path.read_text().splitlines().index('  <joint name="j2" type="revolute">') + 1
    assert f"{path}:{line}:" in str(record[0].message)
    assert robot.dof == 2


def test_strict_turns_warnings_into_errors(tmp_path):
    path = write(tmp_path, "warn.urdf", massless_tip=True)
    with pytest.raises(sdem.DescriptionError, match=r"joint `j2` moves only massless(.|\n)*rejected because loading is strict"):
        sdem.load(path, strict=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sdem.load(EXAMPLES / "arm7.urdf", strict=True)


def test_friction_is_rigid_body_unless_asked(tmp_path):
    path = write(tmp_path, "one.urdf")
    rigid = sdem.load(path).compile(functions=["inverse_dynamics"])
    rough = sdem.load(path, friction=True).compile(functions=["inverse_dynamics", "friction"])
    q, qd, qdd = np.array([0.3]), np.array([-2.0]), np.array([0.7])
    extra = rough.inverse_dynamics(q, qd, qdd) - rigid.inverse_dynamics(q, qd, qdd)
    assert np.allclose(extra, [0.5 * -2.0 - 0.25], rtol=1e-14)
    assert "friction" not in sdem.load(path).compile().functions


def test_snap_angles_rounds_near_right_angles_with_a_note(tmp_path):
    path = write(tmp_path, "near.urdf")
    text = path.read_text().replace(
        "<axis xyz=\"0 0 1\"/>", "<origin rpy=\"0 1.570796325 0\"/>\n    <axis xyz=\"0 0 1\"/>"
    )
    tool = """  <link name="tool"/>
  <joint name="mount" type="fixed">
    <parent link="arm"/>
    <child link="tool"/>
  </joint>
</robot>
"""
    path.write_text(text.replace("</robot>\n", tool))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        as_written = sdem.load(path)
    with pytest.warns(sdem.DescriptionWarning, match=r"pitch 1.570796325 snapped to π/2"):
        snapped = sdem.load(path, snap_angles=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        untouched = sdem.load(path, snap_angles=1e-12)
    fk = lambda r: r.compile(functions=["fk_tool"]).fk_tool(np.zeros(1))  # noqa: E731
    pitch = np.pi / 2
    exact = np.array([[np.cos(pitch), 0, np.sin(pitch)], [0, 1, 0], [-np.sin(pitch), 0, np.cos(pitch)]])
    assert np.abs(fk(snapped)[:3, :3] - exact).max() <= 1e-15
    assert np.abs(fk(as_written)[:3, :3] - exact).max() > 1e-10
    assert np.array_equal(fk(untouched), fk(as_written))
    for bad in (0.0, -1e-6, float("nan")):
        with pytest.raises(ValueError, match="snap_angles: a tolerance in radians"):
            sdem.load(path, snap_angles=bad)
