"""The eight IK branches of an SRS arm at one redundancy value, from one branch's frames.

For an SRS arm such as the iiwa (consecutive axes meet, no link offsets), three
*flips* map a configuration to another with the same flange pose and the same
shoulder, elbow and wrist points:

- shoulder flip (branch bit 0, sign of q2): ``q1 + π, −q2, q3 + π``;
- elbow flip (bit 1, sign of q4): ``q3 + π, −q4, q5 + π``;
- wrist flip (bit 2, sign of q6): ``q5 + π, −q6, q7 + π``.

A flip rotates the frames of the two links it passes through by π about one of
their own axes and leaves every other frame and every joint origin where it was.
So, with branch 0 as reference, link i of branch b has the orientation
``R_i^(b) = R_i F_{b,i}`` with ``F_{b,i}`` a diagonal matrix of ±1, and its joint axis
``z_i^(b) = s_{b,i} z_i`` with ``s_{b,i} = F_{b,i}[2, 2]``. Consequences used here:

- the Jacobians differ by column signs, ``J^(b) = J diag(s_b)``, so the singular
  values, ``C_x = J C_q Jᵀ`` and every index derived from them are shared by the eight
  branches, and ``Jᵀ w`` differs by signs only;
- gravity differs (the centres of mass sit off the axes) but is linear in the
  signs: ``τ_g,j^(b) = g s_{b,j} e_z · (z_j × Σ_{i≥j} (M_i (o_i − o_j) + R_i F_{b,i} h_i))``
  with ``M_i`` the mass and ``h_i = m_i c_i`` the first moment (kg·m, link frame) of
  link i (the tool counted with the last link), so all eight follow from the
  reference frames by one small matrix product.

Whether the inverse kinematics' branch b at a fixed swivel angle is this flip of
its branch 0 is a property of the IK, checked in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.kinematics.forward import ChainFrames, chain_frames
from pipeline.kinematics.gravity import STANDARD_GRAVITY_M_S2, link_masses_and_coms
from pipeline.robots.model import MassSet, SerialArm, Tool
from pipeline.types import FloatArray, IntArray

N_BRANCHES = 8
# First joint (0-based) of the shoulder, elbow and wrist flips: bits 0, 1, 2.
FLIP_FIRST_JOINTS = (0, 2, 4)
_SIGN_TOLERANCE = 1e-12
# A generic configuration (rad) from which the frame signs are read off.
_PROBE_Q = (0.31, 0.72, -0.53, 1.14, -0.97, 0.45, 1.83)


@dataclass(frozen=True)
class BranchSigns:
    """Frame signs of the eight branches relative to branch 0.

    ``link_axes[b, i, k]`` is ``F_{b,i}[k, k]``: +1 or −1 for local axis k of link i
    in branch b (shape ``(8, n, 3)``).
    """

    link_axes: FloatArray

    @property
    def joint_axes(self) -> FloatArray:
        """``s_{b,i}``: the sign of joint axis i in branch b, shape ``(8, n)``."""
        return self.link_axes[..., 2]


def _flip_tables() -> tuple[FloatArray, FloatArray]:
    """Per branch b: the sign and the shift (rad) its flips apply to each joint, ``(8, 7)`` each."""
    shift = np.zeros((N_BRANCHES, 7))
    sign = np.ones((N_BRANCHES, 7))
    for b in range(N_BRANCHES):
        for bit, first in enumerate(FLIP_FIRST_JOINTS):
            if b >> bit & 1:
                shift[b, first] += np.pi
                shift[b, first + 2] += np.pi
                sign[b, first + 1] *= -1.0
    return sign, shift


_FLIP_SIGN, _FLIP_SHIFT = _flip_tables()


def flip(q: FloatArray, branch: IntArray | int) -> FloatArray:
    """Apply the flips of the set bits of ``branch`` to ``q[..., 7]``, angles wrapped to (−π, π].

    ``branch`` (0–7) broadcasts with ``q``'s leading shape. The flips are involutions
    and commute, so ``flip(q_b, b)`` takes branch b's configuration back to branch 0's.
    """
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (7,):
        raise ValueError(f"q must have shape (..., 7), got {q.shape}")
    index = np.asarray(branch)
    if not np.all((index >= 0) & (index < N_BRANCHES)):
        raise ValueError(f"branch numbers are 0 to {N_BRANCHES - 1}, got {index}")
    from pipeline.kinematics.flip_kernels import flip_rows  # loads numba on first use

    lead = np.broadcast_shapes(q.shape[:-1], index.shape)
    rows = np.ascontiguousarray(np.broadcast_to(q, lead + (7,))).reshape(-1, 7)
    out = np.empty(rows.shape)
    flip_rows(rows, np.broadcast_to(index, lead).astype(np.int64).ravel(), _FLIP_SIGN, _FLIP_SHIFT, out)
    flipped: FloatArray = out.reshape(lead + (7,))
    return flipped


def flip_configurations(q: FloatArray) -> FloatArray:
    """The eight flips of ``q[..., 7]``, shape ``(..., 8, 7)``, angles wrapped to (−π, π].

    Entry b applies the flips of the set bits of b; entry 0 is ``q`` itself (wrapped).
    """
    q = np.asarray(q, dtype=float)
    return flip(q[..., None, :], np.arange(N_BRANCHES))


# The signs read off each arm, by its identity (the arm is kept so that the identity stays its own).
_SIGNS: dict[int, tuple[SerialArm, BranchSigns]] = {}


def branch_signs(arm: SerialArm) -> BranchSigns:
    """Read the frame signs of the eight flips off ``arm``'s kinematics (once per arm object).

    Raises :class:`ValueError` when the arm does not have the flip structure (a
    flip moves a joint origin or turns a frame other than by π about its own axes).
    """
    known = _SIGNS.get(id(arm))
    if known is not None and known[0] is arm:
        return known[1]
    signs = _read_signs(arm)
    _SIGNS[id(arm)] = (arm, signs)
    return signs


def _read_signs(arm: SerialArm) -> BranchSigns:
    """:func:`branch_signs` read afresh."""
    if arm.n_joints != 7:
        raise ValueError(f"the flip structure needs a 7-joint SRS arm, {arm.name} has {arm.n_joints}")
    frames = chain_frames(arm, flip_configurations(np.asarray(_PROBE_Q)))
    relative = np.einsum("bnji,bnjk->bnik", frames.rotations[:1], frames.rotations)
    diagonal = np.diagonal(relative, axis1=-2, axis2=-1)
    signs = np.sign(diagonal)
    signs.setflags(write=False)  # shared by every caller
    exact = np.abs(relative - signs[..., None] * np.eye(3)).max() <= _SIGN_TOLERANCE
    fixed = np.abs(frames.positions - frames.positions[:1]).max() <= _SIGN_TOLERANCE
    if not (exact and fixed):
        raise ValueError(f"{arm.name} does not have the SRS flip structure")
    return BranchSigns(link_axes=signs)


def branch_gravity_torques(
    arm: SerialArm,
    masses: MassSet,
    tool: Tool,
    frames: ChainFrames,
    signs: BranchSigns,
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2,
    flips: tuple[int, ...] = tuple(range(N_BRANCHES)),
) -> FloatArray:
    """Holding torques (N·m) of the branch flips ``flips`` from branch 0's ``frames``, ``(..., len(flips), n)``.

    ``frames`` are the link frames of the reference configurations (leading shape
    ``S``); entry f of the result is :func:`pipeline.kinematics.gravity.gravity_torques` of the
    configuration whose frames are ``R_i F_{b,i}`` with ``b = flips[f]`` (that branch's
    flip; all eight by default, ``(0,)`` for the reference itself), gravity along −z of
    the base. One matrix product for all of them.
    """
    from pipeline.kinematics import gravity_kernels  # loads numba on first use

    mass, com = link_masses_and_coms(arm, masses, tool)
    n = arm.n_joints
    link_mass = mass[:n].copy()
    link_mass[-1] += mass[n]
    moment = mass[:n, None] * com[:n]
    moment[-1] += mass[n] * com[n]
    rot, pos = frames.rotations, frames.positions
    lead = pos.shape[:-2]
    # The lever sums L_j^(b) = Σ_{i≥j} (M_i (o_i − o_j) + R_i F_{b,i} h_i), x and y only,
    # for every branch b and joint j in one product: the rows (x, y) of every R_i and
    # o_i, shape (..., 2, 4n), against a constant (4n, 8n) matrix.
    lower = np.tril(np.ones((n, n)))  # [i ≥ j], rows i, columns j
    picked = list(flips)
    count = len(picked)
    rotation_part = (signs.link_axes[picked] * moment)[:, :, :, None] * lower[None, :, None, :]  # (b, i, k, j)
    rotation_part = np.moveaxis(rotation_part, 0, 2).reshape(3 * n, count * n)
    suffix_mass = lower.T @ link_mass  # M_{≥j}
    position_part = link_mass[:, None] * lower - np.diag(suffix_mass)  # (i, j)
    table = np.vstack([rotation_part, np.tile(position_part, (1, count))])
    flat_rot = np.ascontiguousarray(rot).reshape((-1, n, 3, 3))
    rows = np.empty((flat_rot.shape[0], 2, 4 * n))
    gravity_kernels.lever_rows(flat_rot, np.ascontiguousarray(pos).reshape((-1, n, 3)), rows)
    lever = (rows.reshape(-1, 4 * n) @ table).reshape((-1, 2, count, n))
    # e_z · (z_j × L_j) with z_j^(b) = s_{b,j} z_j, times g.
    out = np.empty((flat_rot.shape[0], count, n))
    gravity_kernels.lever_torques(flat_rot, lever, gravity_m_s2 * signs.joint_axes[picked], out)
    torques: FloatArray = out.reshape(lead + (count, n))
    return torques
