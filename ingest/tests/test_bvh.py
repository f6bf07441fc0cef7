"""BVH parsing and forward kinematics against hand-computed chains."""
from __future__ import annotations

import numpy as np
import pytest

from ingest.bvh import forward_kinematics, parse

from .conftest import VECTORS


def rx(d):
    a = np.radians(d); c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(d):
    a = np.radians(d); c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(d):
    a = np.radians(d); c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


CHAIN = """HIERARCHY
ROOT A
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT B
  {
    OFFSET 0 2 0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT C
    {
      OFFSET 1 0 0
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 0 0 3
      }
    }
  }
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 2 3 30 40 50 10 20 30 5 -15 25
0 0 0 0 0 0 0 0 0 0 0 0
"""


def test_fk_matches_hand_computed_chain_zxy_zyx_xyz():
    b = parse("chain.bvh", CHAIN)
    assert [j.rotation_order for j in b.joints] == ["ZXY", "ZYX", "XYZ"]
    assert b.sample_rate == 30.0
    k = forward_kinematics(b)
    ra = rz(30) @ rx(40) @ ry(50)  # ZXY: R = Rz · Rx · Ry
    rb = ra @ (rz(10) @ ry(20) @ rx(30))  # ZYX
    rc = rb @ (rx(5) @ ry(-15) @ rz(25))  # XYZ
    pa = np.array([1.0, 2, 3])
    pb = pa + ra @ [0, 2, 0]
    pc = pb + rb @ [1, 0, 0]
    end = pc + rc @ [0, 0, 3]
    np.testing.assert_allclose(k.positions[0], [pa, pb, pc], atol=1e-12)
    np.testing.assert_allclose(k.rotations[0, 2], rc, atol=1e-12)
    np.testing.assert_allclose(k.end_sites[2][0], end, atol=1e-12)
    # All zero: the rest pose is the offsets stacked.
    np.testing.assert_allclose(k.positions[1], [[0, 0, 0], [0, 2, 0], [1, 2, 0]], atol=1e-12)


def test_position_channels_on_a_child_replace_its_offset():
    text = """HIERARCHY
ROOT R
{
  OFFSET 0 0 0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT H
  {
    OFFSET 0 90 -3
    CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
    End Site
    {
      OFFSET 0 0 0
    }
  }
}
MOTION
Frames: 1
Frame Time: 0.0333333
0 0 0 0 0 0 1 92 -400 0 0 90
"""
    b = parse("bn.bvh", text)
    k = forward_kinematics(b)
    np.testing.assert_allclose(k.positions[0, 1], [1, 92, -400])  # not offset + position
    np.testing.assert_allclose(k.rotations[0, 1], ry(90), atol=1e-12)
    rest = forward_kinematics(b, rest=True)
    np.testing.assert_allclose(rest.positions[0, 1], [0, 90, -3])


@pytest.mark.parametrize("eol", ["\n", "\r\n", "\r"])
def test_line_endings_do_not_matter(eol):
    text = VECTORS.joinpath("tiny.bvh").read_text()
    a = parse("lf.bvh", text)
    b = parse("x.bvh", text.replace("\n", eol))
    assert a.names == b.names and a.frames == b.frames == 61
    np.testing.assert_array_equal(a.motion, b.motion)


def test_mixed_endings_header_crlf_motion_lf():
    text = VECTORS.joinpath("tiny.bvh").read_text()
    head, motion = text.split("MOTION\n")
    b = parse("mixed.bvh", head.replace("\n", "\r\n") + "MOTION\r\n" + motion)
    assert b.frames == 61 and len(b.joints) == 31
    assert b.sample_rate == 120.0


def test_end_sites_and_channel_layout_of_tiny():
    b = parse(VECTORS / "tiny.bvh")
    assert b.motion.shape == (61, 96)
    assert b.joints[b.index("Head")].end_site is not None
    assert b.joints[0].channels[:3] == ["Xposition", "Yposition", "Zposition"]
