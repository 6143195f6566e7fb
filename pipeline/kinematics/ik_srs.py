"""Closed-form inverse kinematics of SRS arms (KUKA LBR iiwa) and their redundancy parameters.

Over 400 lines on purpose: one derivation — the swivel and the E1 parameterisations, the branch
flips and the singularity flags all work on the same shoulder-elbow-wrist quantities, and
splitting them would pass those intermediate arrays across module boundaries.

Geometry (base frame, controller joint signs, :mod:`pipeline.robots.iiwa`). At q = 0 the
iiwa stands straight up and its joint axes are z, y, z, −y, z, y, z, so the flange
rotation is ``R_F = Rz(q1) Ry(q2) Rz(q3) Ry(−q4) Rz(q5) Ry(q6) Rz(q7)``. Axes 1–3 meet
at the shoulder ``S = (0, 0, d_bs)``, axes 5–7 at the wrist point ``W = p_F − d_wf z_F``,
and the elbow ``E`` (joint 4's origin) lies ``d_se`` from ``S`` and ``d_ew`` from ``W``.

Two redundancy parameters, each giving 8 branches ``b = bit0 + 2·bit1 + 4·bit2``:

- :func:`ik_swivel` — the swivel angle β of seed ``000`` §2.2 eq. (4): the elbow is
  ``E = C + R (cos β u + sin β (u × r))`` with ``r = SW/|SW|``, ``C = S + l'_1 r``
  (the paper prints ``S − l'_1 r``, a typo), ``l'_1 = (|SW|² − d_ew² + d_se²)/(2|SW|)``,
  ``R = √(d_se² − l'_1²)`` and ``u`` the reference of :func:`swivel_references`
  (the normalised projection of base z onto the self-motion plane away from vertical).
  bit0 = 1 when q2 < 0, bit1 = 1 when q4 < 0, bit2 = 1 when q6 < 0. All 8 branches of
  one β put the elbow at the same point; they are related by three flips, each
  exact everywhere (angles mod 2π): shoulder ``(q1 + π, −q2, q3 + π)``, elbow
  ``(q3 + π, −q4, q5 + π)``, wrist ``(q5 + π, −q6, q7 + π)``.
- :func:`ik_e1` — KUKA's E1 = q3 (seed ``002`` §II-B: joint 3 held, the remaining 6R
  arm solved in closed form). bit0 = 1 for the overhead solution (KUKA status bit 0,
  see :func:`kuka_status`), bit1 = 1 when q4 < 0, bit2 = 1 when q6 < 0.

Conventions at singular values, where a joint pair only fixes a sum or difference:

- stretched arm (q4 = 0, ``R = 0``): β still fixes the plane of the (vanishing)
  elbow bend, so q3 is the limit of the bent solutions as the arm straightens and
  q(β) stays continuous into the stretched pose;
- q2 = 0 (elbow on axis 1) and q6 = 0 (forearm along the flange axis): the pair
  (q1, q3) or (q5, q7) is split evenly, ``q1 = q3 = (q1 + q3)/2`` (``q3 = −q1`` when
  the middle angle is π), for the positive-sign branch; the flipped branch follows
  from the flip rule;
- wrist point on axis 1 in :func:`ik_e1`: q1 = 0.

Angles are returned in [−π, π] (rad); since every iiwa limit is below π, this is the
only representative that can be inside the limits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pipeline.exceptions import InputError
from pipeline.kinematics.branches import N_BRANCHES
from pipeline.kinematics.forward import chain_frames
from pipeline.kinematics.swivel_reference import SwivelReference, stereographic_references
from pipeline.robots.model import SerialArm
from pipeline.types import BoolArray, FloatArray, IntArray

# A wrist point up to this far (m) outside [|d_se − d_ew|, d_se + d_ew] counts as reached
# (the stretched or folded arm, within round-off).
REACH_TOL_M = 1e-12
# Singularity flags: |sin q4| (elbow), |sin q6| (wrist) below this, or the wrist point
# closer than SHOULDER_SINGULAR_M (m) to axis 1 (the base z axis through the shoulder).
SINGULAR_SIN = 1e-6
SHOULDER_SINGULAR_M = 1e-6
# |sin| of q2 or q6 (and the wrist point's distance to axis 1 in m, for ik_e1) at or
# below which the singular-value conventions of the module docstring apply.
DEGENERATE = 1e-12
# KUKA status bit 0: a wrist point closer than this (m) to the plane x = 0 of A1's frame
# counts as the ground area (both solutions of the bit coincide there).
STATUS_PLANE_TOL_M = 1e-12
# Swivel reference: the seed's projection of base z holds where the shoulder–wrist axis
# is more than REFERENCE_OUTER_RAD from vertical; inside REFERENCE_INNER_RAD the
# projection of FALLBACK_AXIS is used, with a smoothstep blend in between.
REFERENCE_OUTER_RAD = math.radians(10.0)
REFERENCE_INNER_RAD = math.radians(5.0)
FALLBACK_AXIS = (-1.0, 0.0, 0.0)

_AXES_AT_ZERO = np.array([[0, 0, 1], [0, 1, 0], [0, 0, 1], [0, -1, 0], [0, 0, 1], [0, 1, 0], [0, 0, 1]], float)
_LAYOUT_TOL = 1e-12


@dataclass(frozen=True)
class _Geometry:
    """The SRS lengths of an arm (m) and its joint ranges ``|q_i| <= q_max[i]`` (rad)."""

    d_bs: float
    d_se: float
    d_ew: float
    d_wf: float
    q_max: tuple[float, ...]


_GEOMETRIES: dict[tuple[object, ...], _Geometry] = {}


def _geometry(arm: SerialArm) -> _Geometry:
    """Check that ``arm`` has the iiwa's SRS layout and return its lengths.

    The layout (axes z, y, z, −y, z, y, z at q = 0, every joint origin on the base z
    axis, links 3 and 7 unrotated at q = 0) is what the closed forms here assume;
    another arm raises :class:`InputError`.
    """
    key = (arm.joint_xyz_m, arm.joint_rpy_rad, arm.flange_offset_m, arm.q_max_rad)
    geometry = _GEOMETRIES.get(key)
    if geometry is None:
        geometry = _GEOMETRIES[key] = _check_layout(arm)
    return geometry


def _check_layout(arm: SerialArm) -> _Geometry:
    if arm.n_joints != 7:
        raise InputError(f"{arm.name} has {arm.n_joints} joints; the SRS inverse kinematics needs 7", field="arm")
    frames = chain_frames(arm, np.zeros(7))
    pos = frames.positions
    layout_ok = (
        np.abs(frames.axes - _AXES_AT_ZERO).max() <= _LAYOUT_TOL
        and np.abs(pos[:, :2]).max() <= _LAYOUT_TOL
        and np.abs(frames.rotations[2] - np.eye(3)).max() <= _LAYOUT_TOL
        and np.abs(frames.rotations[6] - np.eye(3)).max() <= _LAYOUT_TOL
    )
    if not layout_ok:
        raise InputError(
            f"{arm.name} does not have the iiwa SRS layout "
            "(axes z, y, z, -y, z, y, z through the base z axis at q = 0)",
            field="arm",
        )
    z = pos[:, 2]
    return _Geometry(
        d_bs=float(z[1]),
        d_se=float(z[3] - z[1]),
        d_ew=float(z[5] - z[3]),
        d_wf=float(z[6] + arm.flange_offset_m - z[5]),
        q_max=tuple(float(m) for m in arm.q_max_rad),
    )


@dataclass(frozen=True)
class IKSolutions:
    """The 8 closed-form branches at each redundancy value.

    ``q`` (``(..., 8, 7)``, rad) holds NaN wherever ``valid`` is False.
    ``reachable`` (``(...)``) says the wrist point is within the arm's reach.
    ``within_limits`` (``(..., 8)``): the branch has a solution and every joint is in its
    range, ``|q_i| <= q_max_i``. ``valid`` = reachable & within limits & finite, which
    here is the same array: a solution exists only for a reachable pose, and it is finite.
    Singularity flags (thresholds :data:`SINGULAR_SIN`, :data:`SHOULDER_SINGULAR_M`):
    ``wrist_singular`` (``(..., 8)``, |sin q6| small), ``shoulder_singular`` (``(...)``,
    wrist point near axis 1), ``elbow_singular`` (``(...)``, arm stretched or folded,
    |sin q4| small); they are False where no solution exists.
    """

    q: FloatArray
    reachable: BoolArray
    within_limits: BoolArray
    valid: BoolArray
    wrist_singular: BoolArray
    shoulder_singular: BoolArray
    elbow_singular: BoolArray


@dataclass(frozen=True)
class SelfMotion:
    """The self-motion of flange poses in closed form, as functions of the swivel angle β.

    With ``K[..., 0] + K[..., 1] cos β + K[..., 2] sin β`` for ``K`` = ``shoulder``
    (``(..., 3, 3, 3)``) one gets the shoulder rotation ``Rz(q1) Ry(q2) Rz(q3)`` of the
    branches with bit1 = 0 (its columns are ``[−h, −d × r, e]``: e the upper-arm
    direction, d the elbow direction of eq. (4), h the unit vector normal to e in the
    S-E-W plane pointing toward SW), and with ``K`` = ``wrist`` the wrist rotation
    ``Rz(q5) Ry(q6) Rz(q7) = R_4ᵀ R_F`` of the same branches (R_4: link 4's rotation). ``elbow`` is
    ``|q4|`` (rad), ``wrist_point`` W (m, base frame), ``reachable`` as in
    :class:`IKSolutions`. Leading shape ``(...)`` is the poses'.
    """

    reachable: BoolArray
    elbow: FloatArray
    shoulder: FloatArray
    wrist: FloatArray
    wrist_point: FloatArray
    q_max: tuple[float, ...]


def swivel_references(directions: FloatArray, reference: SwivelReference = SwivelReference.SEED) -> FloatArray:
    """The reference ``u`` of the swivel angle for shoulder–wrist directions ``r[..., 3]``.

    ``reference`` selects the definition (:mod:`pipeline.kinematics.swivel_reference`);
    the stereographic one is :func:`~pipeline.kinematics.swivel_reference.stereographic_references`.
    The seed's, described here, is the default.

    ``u = normalise(w − (w·r) r)`` with ``w = (1 − t) e_z + t a``, ``a`` =
    :data:`FALLBACK_AXIS` (base −x) and ``t`` the smoothstep of ``|r_z|`` from 0 at
    ``cos(REFERENCE_OUTER_RAD)`` (10° from vertical) to 1 at ``cos(REFERENCE_INNER_RAD)``
    (5°). Outside the 10° cones ``u`` is exactly the seed's projection of base z.
    A tangent field on the sphere must vanish somewhere, so ``u`` is continuous
    except at the two directions where ``w ∥ r``: one inside each blend ring, in the
    base xz plane, above the shoulder toward −x and below it toward +x (9.08°
    from vertical for these cones). There (``|w − (w·r) r| <= DEGENERATE``) the
    projection of base y is used instead.
    """
    r = np.asarray(directions, dtype=float)
    if reference is SwivelReference.STEREOGRAPHIC:
        return stereographic_references(r)
    s = np.clip(
        (np.abs(r[..., 2]) - math.cos(REFERENCE_OUTER_RAD))
        / (math.cos(REFERENCE_INNER_RAD) - math.cos(REFERENCE_OUTER_RAD)),
        0.0,
        1.0,
    )
    t = s * s * (3.0 - 2.0 * s)
    w = (1.0 - t)[..., None] * np.array([0.0, 0.0, 1.0]) + t[..., None] * np.asarray(FALLBACK_AXIS)
    p = w - np.sum(w * r, axis=-1, keepdims=True) * r
    norm = np.linalg.norm(p, axis=-1, keepdims=True)
    degenerate = norm <= DEGENERATE
    if degenerate.any():
        y = np.array([0.0, 1.0, 0.0])
        p_y = y - r[..., 1:2] * r
        p = np.where(degenerate, p_y, p)
        norm = np.linalg.norm(p, axis=-1, keepdims=True)
    out: FloatArray = p / norm
    return out


@dataclass(frozen=True)
class _WristGeometry:
    """Per-pose quantities shared by both parameterisations."""

    rotation: FloatArray  # (..., 3, 3) flange rotation (non-finite poses replaced by I)
    wrist_point: FloatArray  # (..., 3) m
    shoulder_wrist: FloatArray  # (..., 3) W − S, m
    length: FloatArray  # (...) |SW|, m
    cos4: FloatArray  # (...) cos q4
    sin4: FloatArray  # (...) |sin q4|
    reachable: BoolArray  # (...)


def _check_poses(flange_poses: FloatArray) -> FloatArray:
    poses = np.asarray(flange_poses, dtype=float)
    if poses.shape[-2:] != (4, 4):
        raise InputError(f"flange poses must have shape (..., 4, 4), got {poses.shape}", field="flange_poses")
    return poses


def _lead_shape(poses: FloatArray, parameter: FloatArray, name: str) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(poses.shape[:-2], parameter.shape)
    except ValueError:
        raise InputError(
            f"{name} of shape {parameter.shape} does not broadcast with poses of leading shape {poses.shape[:-2]}",
            field=name,
        ) from None


def _wrist_geometry(geo: _Geometry, poses: FloatArray) -> _WristGeometry:
    finite: BoolArray = np.all(np.isfinite(poses), axis=(-1, -2))
    poses = np.where(finite[..., None, None], poses, np.eye(4))
    rotation = poses[..., :3, :3]
    wrist = poses[..., :3, 3] - geo.d_wf * rotation[..., :, 2]
    sw = wrist - np.array([0.0, 0.0, geo.d_bs])
    length = np.linalg.norm(sw, axis=-1)
    reachable = (
        finite & (length <= geo.d_se + geo.d_ew + REACH_TOL_M) & (length >= abs(geo.d_se - geo.d_ew) - REACH_TOL_M)
    )
    cos4 = np.clip((length**2 - geo.d_se**2 - geo.d_ew**2) / (2.0 * geo.d_se * geo.d_ew), -1.0, 1.0)
    sin4 = np.sqrt((1.0 - cos4) * (1.0 + cos4))
    return _WristGeometry(rotation, wrist, sw, length, cos4, sin4, reachable)


def self_motions(
    arm: SerialArm, flange_poses: FloatArray, reference: SwivelReference = SwivelReference.SEED
) -> SelfMotion:
    """The closed-form self-motion (:class:`SelfMotion`) of flange poses ``(..., 4, 4)`` (m, base frame),
    β measured from ``reference``."""
    geo = _geometry(arm)
    wg = _wrist_geometry(geo, _check_poses(flange_poses))
    length = wg.length[..., None]
    r = np.where(length > 0.0, wg.shoulder_wrist / np.where(length > 0.0, length, 1.0), np.array([0.0, 0.0, 1.0]))
    u = swivel_references(r, reference)
    v = np.cross(u, r)
    # Angle α between the upper arm and r: cos α ∝ d_se + d_ew cos q4, sin α ∝ d_ew |sin q4|.
    ca = geo.d_se + geo.d_ew * wg.cos4
    sa = geo.d_ew * wg.sin4
    norm = np.hypot(ca, sa)
    safe = np.where(norm > 0.0, norm, 1.0)
    ca, sa = np.where(norm > 0.0, ca / safe, 1.0)[..., None], (sa / safe)[..., None]
    zero = np.zeros_like(r)
    # Columns of the shoulder rotation as (const, cos β, sin β) coefficients, d = cos β u + sin β v:
    # X = −h = ca d − sa r, Y = −(d × r) = −cos β v + sin β u, Z = e = ca r + sa d.
    col_x = np.stack([-sa * r, ca * u, ca * v], axis=-2)
    col_y = np.stack([zero, -v, u], axis=-2)
    col_z = np.stack([ca * r, sa * u, sa * v], axis=-2)
    shoulder = np.stack([col_x, col_y, col_z], axis=-1)  # (..., term, row, col)
    c4, s4 = wg.cos4[..., None, None], wg.sin4[..., None, None]
    # R_4 = R_sh Ry(−q4): X4 = c4 X + s4 Z, Y4 = Y, Z4 = −s4 X + c4 Z (the forearm direction).
    elbow_frame = np.stack([c4 * col_x + s4 * col_z, col_y, c4 * col_z - s4 * col_x], axis=-1)
    wrist = np.einsum("...tki,...kj->...tij", elbow_frame, wg.rotation)
    return SelfMotion(
        reachable=wg.reachable,
        elbow=np.arctan2(wg.sin4, wg.cos4),
        shoulder=shoulder,
        wrist=wrist,
        wrist_point=wg.wrist_point,
        q_max=geo.q_max,
    )


def _zyz(
    m00: FloatArray,
    m10: FloatArray,
    m01: FloatArray,
    m11: FloatArray,
    m02: FloatArray,
    m12: FloatArray,
    m22: FloatArray,
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Angles ``(a, b, c)``, ``b`` in [0, π], with ``Rz(a) Ry(b) Rz(c) = M`` (entries of M given).

    ``a`` comes from M's third column, ``c`` from the first two rows rotated by −a, so
    the product reproduces M to round-off however close ``b`` is to 0 or π; at
    ``sin b <= DEGENERATE`` the even split of the module docstring sets ``a``.
    """
    rho = np.hypot(m02, m12)
    a = np.arctan2(m12, m02)
    safe = np.where(rho > 0.0, rho, 1.0)
    ca, sa = m02 / safe, m12 / safe
    degenerate = rho <= DEGENERATE
    if degenerate.any():
        split = np.where(m22 >= 0.0, 0.5 * np.arctan2(m10, m00), -0.5 * np.arctan2(m10, -m00))
        a = np.where(degenerate, split, a)
        ca = np.where(degenerate, np.cos(split), ca)
        sa = np.where(degenerate, np.sin(split), sa)
    b = np.arctan2(ca * m02 + sa * m12, m22)
    c = np.arctan2(ca * m10 - sa * m00, ca * m11 - sa * m01)
    return a, b, c


def _flip(angle: FloatArray) -> FloatArray:
    """``angle + π`` represented in (−π, π] for ``angle`` in [−π, π]."""
    out: FloatArray = np.where(angle > 0.0, angle - math.pi, angle + math.pi)
    return out


@dataclass(frozen=True)
class _BaseBranch:
    """Joint angles of branch 0 and their flips at each (pose, β)."""

    q1: FloatArray
    q2: FloatArray
    q3: FloatArray
    q4: FloatArray
    q5: FloatArray
    q6: FloatArray
    q7: FloatArray
    sin6: FloatArray

    def flipped(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """q1, q3, q5, q7 shifted by π."""
        return _flip(self.q1), _flip(self.q3), _flip(self.q5), _flip(self.q7)


def _base_branch(motion: SelfMotion, beta: FloatArray) -> _BaseBranch:
    c, s = np.cos(beta), np.sin(beta)
    sh, wr = motion.shoulder, motion.wrist

    def entry(k: FloatArray, i: int, j: int) -> FloatArray:
        out: FloatArray = k[..., 0, i, j] + k[..., 1, i, j] * c + k[..., 2, i, j] * s
        return out

    q1, q2, q3 = _zyz(*(entry(sh, i, j) for i, j in ((0, 0), (1, 0), (0, 1), (1, 1), (0, 2), (1, 2), (2, 2))))
    m02, m12 = entry(wr, 0, 2), entry(wr, 1, 2)
    q5, q6, q7 = _zyz(entry(wr, 0, 0), entry(wr, 1, 0), entry(wr, 0, 1), entry(wr, 1, 1), m02, m12, entry(wr, 2, 2))
    q4 = np.broadcast_to(motion.elbow, q1.shape)
    return _BaseBranch(q1, q2, q3, q4, q5, q6, q7, np.hypot(m02, m12))


def _branch_bits(b: int) -> tuple[int, int, int]:
    return b & 1, (b >> 1) & 1, (b >> 2) & 1


def _within_limits(base: _BaseBranch, reachable: BoolArray, q_max: tuple[float, ...]) -> BoolArray:
    """``(..., 8)``: reachable and every joint of branch b inside its range."""
    f1, f3, f5, f7 = base.flipped()
    # q2, q4, q6 are the same on every branch up to sign; q1, q3, q5, q7 as is or flipped.
    common = reachable & (np.abs(base.q2) <= q_max[1]) & (np.abs(base.q4) <= q_max[3]) & (np.abs(base.q6) <= q_max[5])
    ok1 = (np.abs(base.q1) <= q_max[0], np.abs(f1) <= q_max[0])
    ok3 = (np.abs(base.q3) <= q_max[2], np.abs(f3) <= q_max[2])
    ok5 = (np.abs(base.q5) <= q_max[4], np.abs(f5) <= q_max[4])
    ok7 = (np.abs(base.q7) <= q_max[6], np.abs(f7) <= q_max[6])
    out = np.empty(base.q1.shape + (N_BRANCHES,), dtype=bool)
    for b in range(N_BRANCHES):
        b0, b1, b2 = _branch_bits(b)
        out[..., b] = common & ok1[b0] & ok3[b0 ^ b1] & ok5[b1 ^ b2] & ok7[b2]
    return out


def swivel_within_limits(motion: SelfMotion, beta: FloatArray) -> BoolArray:
    """``(..., 8)``: whether branch b of :func:`ik_swivel` is valid at ``beta`` (rad, broadcast with the poses)."""
    base = _base_branch(motion, np.asarray(beta, dtype=float))
    return _within_limits(base, np.broadcast_to(motion.reachable, base.q1.shape), motion.q_max)


# States per block of ik_swivel and ik_e1: the blocks' intermediate arrays stay small.
_BLOCK = 16_384


def ik_swivel(
    arm: SerialArm, flange_poses: FloatArray, beta: FloatArray, reference: SwivelReference = SwivelReference.SEED
) -> IKSolutions:
    """All 8 branches at swivel angles ``beta`` (rad, from ``reference``) for flange poses ``(..., 4, 4)``
    (m, base frame).

    Leading shapes of the poses and of ``beta`` broadcast. Branch bits and conventions
    are those of the module docstring.
    """
    poses = _check_poses(flange_poses)
    beta = np.asarray(beta, dtype=float)
    lead = _lead_shape(poses, beta, "beta")
    return ik_swivel_of_motions(self_motions(arm, poses, reference), beta, lead)


def ik_swivel_of_motions(motion: SelfMotion, beta: FloatArray, lead: tuple[int, ...]) -> IKSolutions:
    """:func:`ik_swivel` from the self-motions ``motion`` of the poses at swivel angles ``beta`` (rad);
    ``lead`` is the broadcast leading shape of both."""
    pose_lead = motion.reachable.shape
    rows = np.broadcast_to(np.arange(math.prod(pose_lead)).reshape(pose_lead), lead)
    return ik_swivel_of_rows(motion, rows, np.broadcast_to(np.asarray(beta, dtype=float), lead))


def ik_swivel_of_rows(motion: SelfMotion, rows: IntArray, beta: FloatArray) -> IKSolutions:
    """:func:`ik_swivel` of the poses ``rows`` of ``motion`` (indices into its flattened poses, each
    distinct pose's self-motion computed once) at swivel angles ``beta`` (rad, broadcast with ``rows``).

    Two compiled passes (:mod:`pipeline.kinematics.ik_kernels`) with numpy's arc tangents
    between them, in blocks of states; the values are those of the numpy formulation
    (:func:`_base_branch`, :func:`_within_limits` and the flip rules) bit for bit (tested).
    """
    from pipeline.kinematics import ik_kernels as kernels  # loads numba on first use

    rows, beta = np.broadcast_arrays(np.asarray(rows, dtype=np.int64), np.asarray(beta, dtype=float))
    lead = rows.shape
    rows, beta = np.ascontiguousarray(rows).ravel(), np.ascontiguousarray(beta).ravel()
    poses = motion.reachable.size
    shoulder = np.ascontiguousarray(motion.shoulder).reshape(poses, 3, 3, 3)
    wrist = np.ascontiguousarray(motion.wrist).reshape(poses, 3, 3, 3)
    reachable, elbow = motion.reachable.ravel(), np.ascontiguousarray(motion.elbow).ravel()
    count = rows.size
    q = np.empty((count, N_BRANCHES, 7))
    valid = np.empty((count, N_BRANCHES), dtype=bool)
    wrist_singular = np.empty(count, dtype=bool)
    q_max = np.asarray(motion.q_max)
    for start in range(0, count, _BLOCK):
        block = slice(start, min(count, start + _BLOCK))
        size = block.stop - block.start
        matrices, sines, zyz_args = np.empty((2, size, 3, 3)), np.empty((2, size)), np.empty((2, 3, 2, size))
        kernels.swivel_arguments(rows[block], beta[block], shoulder, wrist, matrices, sines, zyz_args)
        angles = np.arctan2(zyz_args[:, :, 0], zyz_args[:, :, 1])  # (side, angle, state)
        degenerate = sines <= DEGENERATE
        if degenerate.any():
            for side in range(2):
                _split_degenerate(matrices[side][degenerate[side]], angles[side], degenerate[side])
        kernels.assemble_swivel(
            rows[block], reachable, elbow, angles, sines[1], q_max, SINGULAR_SIN,
            q[block], valid[block], wrist_singular[block],
        )  # fmt: skip
    horizontal = np.hypot(motion.wrist_point[..., 0], motion.wrist_point[..., 1]).ravel()
    shoulder_singular = (reachable & (horizontal < SHOULDER_SINGULAR_M))[rows]
    elbow_singular = (reachable & (np.sin(elbow) < SINGULAR_SIN))[rows]
    return IKSolutions(
        q=q.reshape(lead + (N_BRANCHES, 7)),
        reachable=reachable[rows].reshape(lead),
        within_limits=valid.reshape(lead + (N_BRANCHES,)),
        valid=valid.reshape(lead + (N_BRANCHES,)).copy(),
        wrist_singular=np.repeat(wrist_singular.reshape(lead)[..., None], N_BRANCHES, axis=-1),
        shoulder_singular=shoulder_singular.reshape(lead),
        elbow_singular=elbow_singular.reshape(lead),
    )


def ik_e1(arm: SerialArm, flange_poses: FloatArray, e1: FloatArray) -> IKSolutions:
    """All 8 branches with joint 3 held at ``e1`` (rad, KUKA's E1) for flange poses ``(..., 4, 4)``.

    With q3 fixed the arm is a 6R arm: q4 = ±acos from the shoulder–wrist distance;
    the wrist point seen from the shoulder after ``Rz(q3) Ry(−q4)`` is a fixed vector
    ``v``, and ``Rz(q1) Ry(q2) v = W − S`` gives ``q2 = φ ± γ`` (``A cos(q2 − φ) = (W − S)_z``,
    ``A = |(v_x, v_z)|``, γ from the wrist point's distance to axis 1) and then q1; the
    wrist follows as in :func:`ik_swivel`.
    bit0 = 0 takes ``+γ``, which puts the wrist point at x ≥ 0 in the frame of axis A1,
    bit0 = 1 takes ``−γ`` (x ≤ 0: KUKA's overhead area); bit1 = 1 when q4 < 0; bit2 = 1
    when q6 < 0. So ``kuka_status`` of branch b is b, except where the two solutions of
    a bit coincide (x = 0, q4 = 0, or q6 = 0, where KUKA counts A6 = 0 as bit 2 set).
    A reachable pose has no solution at an E1 with ``|d_ew sin q4 sin E1|`` above the
    wrist point's distance to axis 1: all branches are then invalid (NaN).
    """
    poses = _check_poses(flange_poses)
    e1 = np.asarray(e1, dtype=float)
    lead = _lead_shape(poses, e1, "e1")
    pose_lead = poses.shape[:-2]
    rows = np.broadcast_to(np.arange(math.prod(pose_lead)).reshape(pose_lead), lead)
    return ik_e1_of_poses(arm, poses.reshape((-1, 4, 4)), rows, np.broadcast_to(e1, lead))


def ik_e1_of_poses(arm: SerialArm, flange_poses: FloatArray, rows: IntArray, e1: FloatArray) -> IKSolutions:
    """:func:`ik_e1` of the flange poses ``flange_poses[rows]`` (``(P, 4, 4)``, m, base frame; each distinct
    pose's wrist geometry computed once) at ``e1`` (rad, broadcast with ``rows``).

    Three compiled passes (:mod:`pipeline.kinematics.ik_kernels`) with numpy's arc tangents
    between them, in blocks of states; the values are those of the numpy formulation bit for
    bit (tested).
    """
    from pipeline.kinematics import ik_kernels as kernels  # loads numba on first use

    geo = _geometry(arm)
    poses = _check_poses(flange_poses).reshape((-1, 4, 4))
    rows, e1 = np.broadcast_arrays(np.asarray(rows, dtype=np.int64), np.asarray(e1, dtype=float))
    lead = rows.shape
    rows, e1 = np.ascontiguousarray(rows).ravel(), np.ascontiguousarray(e1).ravel()
    wg = _wrist_geometry(geo, poses)
    sw_x, sw_y, sw_z = (np.ascontiguousarray(wg.shoulder_wrist[:, i]) for i in range(3))
    rho = np.hypot(sw_x, sw_y)
    count = rows.size
    q = np.empty((count, N_BRANCHES, 7))
    valid = np.empty((count, N_BRANCHES), dtype=bool)
    wrist_singular = np.empty((count, N_BRANCHES), dtype=bool)
    lengths = np.array([geo.d_se, geo.d_ew])
    rotation = np.ascontiguousarray(wg.rotation)
    elbow, sw_angle = np.arctan2(wg.sin4, wg.cos4), np.arctan2(sw_y, sw_x)
    for start in range(0, count, _BLOCK):
        block = slice(start, min(count, start + _BLOCK))
        size, block_rows, block_e1 = block.stop - block.start, rows[block], e1[block]
        phi_args, gamma_args, q1_args = np.empty((2, size, 2)), np.empty((2, size, 2)), np.empty((2, size, 2, 2))
        feasible = np.empty((size, 2), dtype=bool)
        kernels.arm_arguments(
            block_rows, block_e1, wg.sin4, wg.cos4, rho, sw_z, lengths, REACH_TOL_M,
            phi_args, gamma_args, q1_args, feasible,
        )  # fmt: skip
        arm_q, wrist_m = np.empty((size, 2, 2, 4)), np.empty((size, 2, 2, 3, 3))
        sin6, zyz_args = np.empty((size, 2, 2)), np.empty((3, 2, size, 2, 2))
        kernels.wrist_arguments(
            block_rows, block_e1, rotation, elbow, sw_angle, rho, DEGENERATE,
            np.arctan2(phi_args[0], phi_args[1]), np.arctan2(gamma_args[0], gamma_args[1]),
            np.arctan2(q1_args[0], q1_args[1]), arm_q, wrist_m, sin6, zyz_args,
        )  # fmt: skip
        wrist_q = np.arctan2(zyz_args[:, 0], zyz_args[:, 1])  # (a, b, c) = (q5, q6, q7)
        degenerate = sin6 <= DEGENERATE
        if degenerate.any():
            _split_degenerate(wrist_m[degenerate], wrist_q, degenerate)
        kernels.assemble_e1(
            block_rows, wg.reachable, feasible, arm_q, wrist_q, sin6, np.asarray(geo.q_max), SINGULAR_SIN,
            q[block], valid[block], wrist_singular[block],
        )  # fmt: skip
    reachable = wg.reachable[rows]
    horizontal = np.hypot(wg.wrist_point[:, 0], wg.wrist_point[:, 1])
    shoulder = (wg.reachable & (horizontal < SHOULDER_SINGULAR_M))[rows]
    elbow = (wg.reachable & (wg.sin4 < SINGULAR_SIN))[rows]
    return IKSolutions(
        q=q.reshape(lead + (N_BRANCHES, 7)),
        reachable=reachable.reshape(lead),
        within_limits=valid.reshape(lead + (N_BRANCHES,)),
        valid=valid.reshape(lead + (N_BRANCHES,)).copy(),
        wrist_singular=wrist_singular.reshape(lead + (N_BRANCHES,)),
        shoulder_singular=shoulder.reshape(lead),
        elbow_singular=elbow.reshape(lead),
    )


def _split_degenerate(m: FloatArray, angles: FloatArray, degenerate: BoolArray) -> None:
    """The ZYZ angles of the rotations ``m (D, 3, 3)`` whose third column is on the z axis, by the even
    split of :func:`_zyz`, written into ``angles[:, degenerate]`` (``angles (3, ...)``)."""
    a, b, c = _zyz(m[:, 0, 0], m[:, 1, 0], m[:, 0, 1], m[:, 1, 1], m[:, 0, 2], m[:, 1, 2], m[:, 2, 2])
    angles[0][degenerate], angles[1][degenerate], angles[2][degenerate] = a, b, c


def _check_q(q: FloatArray) -> FloatArray:
    q = np.asarray(q, dtype=float)
    if q.shape[-1:] != (7,):
        raise InputError(f"joint angles must have shape (..., 7), got {q.shape}", field="q")
    return q


def branches(q: FloatArray) -> IntArray:
    """Branch index ``b = bit0 + 2·bit1 + 4·bit2`` of ``q[..., 7]``: bits q2 < 0, q4 < 0, q6 < 0."""
    q = _check_q(q)
    out: IntArray = (q[..., 1] < 0.0).astype(np.int64) + 2 * (q[..., 3] < 0.0).astype(np.int64) + 4 * (q[..., 5] < 0.0)
    return out


def swivel_angles(arm: SerialArm, q: FloatArray, reference: SwivelReference = SwivelReference.SEED) -> FloatArray:
    """Swivel angle β (rad, [−π, π]) of configurations ``q[..., 7]`` from ``reference``, the inverse
    of :func:`ik_swivel`.

    The elbow direction d of eq. (4) is read from the x axis of link 3, ``x_3 = R_sh e_x``,
    whose projection on the self-motion plane is ``sign(q4) sign(cos α) cos α · d``
    (α the shoulder angle of the S-E-W triangle). This holds for the stretched arm too,
    where it gives the β of the convention in the module docstring.
    """
    geo = _geometry(arm)
    frames = chain_frames(arm, _check_q(q))
    sw = frames.positions[..., 5, :] - frames.positions[..., 1, :]
    length = np.linalg.norm(sw, axis=-1, keepdims=True)
    r = np.where(length > 0.0, sw / np.where(length > 0.0, length, 1.0), np.array([0.0, 0.0, 1.0]))
    u = swivel_references(r, reference)
    v = np.cross(u, r)
    x3 = frames.rotations[..., 2, :, 0]
    q4 = np.asarray(q)[..., 3]
    sign = np.where(q4 < 0.0, -1.0, 1.0) * np.where(geo.d_se + geo.d_ew * np.cos(q4) < 0.0, -1.0, 1.0)
    out: FloatArray = np.arctan2(sign * np.sum(x3 * v, axis=-1), sign * np.sum(x3 * u, axis=-1))
    return out


def kuka_status(arm: SerialArm, q: FloatArray) -> IntArray:
    """KUKA's status of ``q[..., 7]`` (iiwa_stack ``RedundancyInformation.msg``).

    bit 0 = 1 in the overhead area: the wrist point has x < 0 in the frame of axis A1
    (link 1, which turns with q1 about base z); bit 1 = 1 when A4 < 0; bit 2 = 1 when
    A6 <= 0. Together with E1 = q3 it selects one branch of :func:`ik_e1`. A wrist point
    within :data:`STATUS_PLANE_TOL_M` of the A1 plane (x = 0, where both solutions of
    bit 0 coincide) counts as the ground area, so rounding noise cannot flip the bit.
    """
    _geometry(arm)
    frames = chain_frames(arm, _check_q(q))
    x_a1 = np.sum((frames.positions[..., 5, :] - frames.positions[..., 0, :]) * frames.rotations[..., 0, :, 0], -1)
    q = np.asarray(q)
    out: IntArray = (x_a1 < -STATUS_PLANE_TOL_M).astype(np.int64) + 2 * (q[..., 3] < 0.0) + 4 * (q[..., 5] <= 0.0)
    return out


def kuka_turn(q: FloatArray) -> IntArray:
    """KUKA's turn of ``q[..., 7]``: bit i set when axis A(i+1) < 0 (i = 0…6).

    The third argument of Sunrise's ``LBRE1Redundancy(e1, status, turn)`` (iiwa_stack
    ``RedundancyInformation.msg``). An angle of exactly 0 leaves its bit clear.
    """
    q = _check_q(q)
    weights = np.left_shift(1, np.arange(7, dtype=np.int64))
    out: IntArray = np.sum((q < 0.0) * weights, axis=-1)
    return out
